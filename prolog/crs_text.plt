:- use_module(crs_text).
:- use_module(library(http/json), [json_write_dict/3]).
:- use_module(skill_base).

:- begin_tests(crs_text).

test(bare_names_get_default_directions,
     [forall(member(Text-P, [touch-touch(d2), 'fit'-fit(d1, d2), "insert"-insert(d2),
                              peg_in_hole-peg_in_hole, position_to_s-position_to_s,
                              'approach_to(d1)'-approach_to(d1)]))]) :-
    crs_parse_process(Text, P0),
    assertion(P0 == P).

test(operators_of_the_skill_language) :-
    text_term('a(X) :=> b(X) >> c(X) * d', T),
    assertion(T = (a(V) :=> (b(V) >> (c(V) * d)))),
    term_text(T, Text),
    assertion(sub_string(Text, _, _, _, ":=>")).

test(term_text_is_quoted_and_names_variables) :-
    term_text(f('A b', '$VAR'(1), [l,m]), Text),
    assertion(Text == "f('A b',B,[l,m])").

test(state_text_unquoted) :-
    state_text([[l, m], [s, s]], T),
    assertion(T == "[[l,m],[s,s]]").

test(json_roundtrip) :-
    json_text(_{a: [1, "x", null], b: _{c: true}}, J),
    assertion(atom(J)),
    assertion(\+ sub_atom(J, _, _, _, '\n')),
    json_text_term(J, T),
    assertion(T == json([a=[1, x, @(null)], b=json([c= @(true)])])).

test(json_text_escapes_and_orders) :-
    json_text(_{b: 'q"uo\\te', a: "t\tn\nc\u0001", c: [], d: -1.5e-7, e: 12345678901234567890},
              J),
    assertion(J == '{"a":"t\\tn\\nc\\u0001","b":"q\\"uo\\\\te","c":[],"d":-1.5e-7,"e":12345678901234567890}').

test(json_text_reads_back_as_json_write_dict_writes,
     [forall(member(X, [_{a: [1, "x", null], b: _{c: false}}, ["é ü", 3.25, 'Atom'], "\u0002"]))]) :-
    json_text(X, J),
    with_output_to(atom(K), json_write_dict(current_output, X, [width(0)])),
    json_text_term(J, TJ),
    json_text_term(K, TK),
    assertion(TJ == TK).

test(json_text_refuses_a_compound, [error(type_error(json_term, f(x)))]) :-
    json_text([f(x)], _).

test(json_text_refuses_infinity, [error(domain_error(json_number, _))]) :-
    X is inf,
    json_text(X, _).

test(to_atom, [forall(member(X, [abc, "abc"]))]) :-
    to_atom(X, A),
    assertion(A == abc).

test(unknown_bare_name, [error(existence_error(skill, frobnicate))]) :-
    crs_parse_process(frobnicate, _).

test(not_a_process, [error(type_error(callable, 42))]) :-
    crs_parse_process('42', _).

test(syntax_error, [error(syntax_error(_), _)]) :-
    crs_parse_process('fit(d1,', _).

test(unbound_text, [error(instantiation_error)]) :-
    text_term(_, _).

:- end_tests(crs_text).
