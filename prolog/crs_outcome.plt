:- use_module(crs_outcome).

:- begin_tests(crs_outcome).

test(skill_failed_takes_the_fields_of_why) :-
    crs_outcome_fields('skill_failed(touch(d2),failed(d2,approach_to(d2),[s,m]))', Fs),
    assertion(Fs == [failed, failed, 'touch(d2)', 'approach_to(d2)', approach_to, d2,
                     '[s,m]', s, m, d2, s, m]).

test(a_failed_state_that_is_not_a_pair_is_detail_only) :-
    outcome_fields(adjust_failed(d1, keep_to_leave(d1), [[l, m], x]), Fs),
    assertion(Fs == [adjust_failed, adjust_failed, '', 'keep_to_leave(d1)', keep_to_leave,
                     d1, '[[l,m],x]', '', '']).

test(final_states_in_the_terms_order) :-
    crs_outcome_fields('[d2-[l,s],d1-[s,s]]', Fs),
    assertion(Fs == [states, states, '', '', '', '', '', '', '', d2, l, s, d1, s, s]).

test(one_direction_is_also_the_state) :-
    outcome_fields([d2-[l, s]], Fs),
    assertion(Fs == [states, states, '', '', '', d2, '', l, s, d2, l, s]).

test(shapes,
     [forall(member(T-Head,
                    [ no_switch(fit, [d1-[l, s]])-[no_switch, no_switch, '', fit, fit, '', '[d1-[l,s]]', '', '', d1, l, s],
                      no_stage_after_adjust(d3, [m, s])-[no_stage_after_adjust, no_stage_after_adjust, '', '', '', d3, '[m,s]', m, s],
                      adjust_limit(8)-[adjust_limit, adjust_limit, '', '', '', '', '8', '', ''],
                      timeout(touch_to(d2))-[timeout, timeout, '', 'touch_to(d2)', touch_to, '', '', '', ''],
                      error(type_error(integer, a), ctx)-[error, error, '', '', '', '', 'type_error(integer,a),ctx', '', ''],
                      [s, m]-[state, state, '', '', '', '', '', s, m],
                      not_inserted-[word, not_inserted, '', '', '', '', 'not inserted', '', ''],
                      'Odd one'-[word, 'Odd one', '', '', '', '', 'Odd one', '', ''],
                      frob(a, b)-[other, frob, '', '', '', '', 'frob(a,b)', '', ''],
                      3-[other, '3', '', '', '', '', '3', '', '']
                    ]))]) :-
    outcome_fields(T, Fs),
    assertion(Fs == Head).

test(variables_are_named_not_numbered) :-
    outcome_fields(failed(d2, touch_to(_), [_, X, X]), Fs),
    assertion(Fs == [failed, failed, '', 'touch_to(_)', touch_to, d2, '[_,_A,_A]', '', '']).

test(outcome_text_names_variables) :-
    outcome_text(f(_, X, g(Y, X), Y, _), [quoted(true)], A),
    assertion(A == 'f(_,_A,g(_B,_A),_B,_)').

test(outcome_text_keeps_the_term) :-
    T = f(X),
    outcome_text(T, [], _),
    assertion(var(X)).

test(not_a_term, [error(syntax_error(_))]) :-
    crs_outcome_fields('f(', _).

test(unbound_text, [error(instantiation_error)]) :-
    crs_outcome_fields(_, _).

:- end_tests(crs_outcome).
