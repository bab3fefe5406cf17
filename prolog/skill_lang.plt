:- use_module(skill_lang).
:- user:use_module(skill_lang).   % user files are read with the operators
:- use_module(skill_base).

% Rules defined in this test file (stored by term expansion like a user's).
loop_a(D) :=> loop_b(D).
loop_b(D) :=> loop_a(D).
broken(D) :=> position_to_s(D) * force_to_s(D).
free_body :=> touch_to(_Dir).

:- dynamic user:crs_captured/1.

write_temp(Text, File) :-
    tmp_file_stream(text, File, S),
    write(S, Text),
    close(S).

consult_capturing(File, Errors) :-
    retractall(user:crs_captured(_)),
    setup_call_cleanup(
        asserta((user:message_hook(Term, error, _) :- assertz(user:crs_captured(Term))), Ref),
        load_files(user:File, []),
        erase(Ref)),
    findall(T, user:crs_captured(T), Errors).

:- begin_tests(skill_lang).

test(operator_priorities) :-
    term_to_atom(T, 'a :=> b * c >> d'),
    assertion(T = (a :=> ((b*c) >> d))).

test(rule_file_and_line) :-
    skill_rule(touch(_), Body, File, Line),
    assertion(Body = (approach_to(_) >> touch_to(_))),
    assertion(sub_atom(File, _, _, 0, 'skill_base.pl')),
    assertion(integer(Line)).

test(reduce_touch) :-
    reduce(touch(d2), node(touch(d2), skill, _:_, [node(_, concatenation, _, [A, B])])),
    assertion(A = node(approach_to(d2), control_skill, _, _)),
    assertion(B = node(touch_to(d2), control_skill, _, _)).

test(reduce_task_kind) :-
    process_kind(peg_in_hole, K),
    assertion(K == task).

test(reduce_primitive) :-
    reduce(force_check(d1), T),
    assertion(T == node(force_check(d1), primitive, builtin, [])).

test(unknown_skill, [error(existence_error(skill, wiggle(d2)))]) :-
    reduce(wiggle(d2), _).

test(loop_stopped) :-
    catch(reduce(loop_a(d2), _), error(resource_error(reduction_depth), context(_, Msg)), true),
    assertion(atom(Msg)),
    assertion(sub_atom(Msg, _, _, _, 'loop_a(d2)')).

test(loop_names_rule_file_line) :-
    catch(reduce(loop_a(d2), _), error(resource_error(reduction_depth), context(_, Msg)), true),
    assertion(sub_atom(Msg, 0, _, _, 'skill loop_a(d2) reduces forever')),
    assertion(sub_atom(Msg, _, _, _, 'rule loop_a/1 at ')),
    assertion(sub_atom(Msg, _, _, _, 'skill_lang.plt:6')).

test(unbound_task_head) :-
    catch(process_plan(loop_a(_), _), error(instantiation_error, context(_, Msg)), true),
    assertion(sub_atom(Msg, 0, _, _, 'task loop_a(_) has unbound variables')),
    assertion(sub_atom(Msg, _, _, _, 'skill_lang.plt:6')).

test(unbound_body_variable) :-
    catch(reduce(free_body, _), error(instantiation_error, context(_, Msg)), true),
    assertion(sub_atom(Msg, 0, _, _, 'skill free_body (rule free_body/0 at ')),
    assertion(sub_atom(Msg, _, _, _, 'touch_to(_) has unbound variables')).

test(product_of_two_forces_needs_declaration,
     [error(existence_error(control_skill, broken(d1)), _)]) :-
    reduce(broken(d1), _).

test(plan_fit_goal) :-
    process_plan(fit(d1, d2), task(_, [skill(fit(d1,d2), Stages, Goal)])),
    length(Stages, 2),
    assertion(Goal == [[d2-[[s,l],[l,l],[m,l]]], [d1-[[s,s]]]]).

test(plan_default_goal) :-
    process_plan(touch(d2), task(_, [skill(_, _, Goal)])),
    assertion(Goal == [[d2-[[s,s]]]]).

test(same_direction_twice, [error(domain_error(distinct_directions, _), _)]) :-
    process_plan(approach_to(d1) * keep_to_leave(d1), _) .

test(bad_mode, [error(domain_error(control_mode, velocity))]) :-
    skill_lang:expand_skill_term(control_skill(x(_), velocity, [], [], []), f, 1, _).

test(bad_set, [error(domain_error(state_set, [[s,q]]))]) :-
    skill_lang:expand_skill_term(control_skill(x(_), force, [[s,q]], [], []), f, 1, _).

test(bad_direction, [error(domain_error(direction, d7), _)]) :-
    reduce(touch(d7), _).

test(clash_with_builtin, [error(permission_error(modify, skill, touch/1), _)]) :-
    skill_lang:expand_skill_term((touch(D) :=> touch_to(D)), '/tmp/other.pl', 3, _).

test(primitive_not_redefinable, [error(permission_error(modify, primitive, force_check/1), _)]) :-
    skill_lang:expand_skill_term((force_check(D) :=> touch_to(D)), '/tmp/other.pl', 3, _).

test(user_file_defines_skill_and_control_skill,
     [cleanup(unload_file(File))]) :-
    write_temp("press_to(D) :=> position_check(D) * force_to_m(D).\n\c
                control_skill(press_to(_), force, [[l,s],[s,s]], [[m,s]], [[l,l]]).\n\c
                slide_press(D1, D2) :=> approach_to(D1) * press_to(D2).\n\c
                my_task :=> touch(d2) >> slide_press(d1, d2).\n", File),
    consult_capturing(File, Errors),
    assertion(Errors == []),
    skill_rule(slide_press(_, _), _, File, Line),
    assertion(Line == 3),
    process_plan(my_task, task(my_task, [S1, S2])),
    assertion(S1 = skill(touch(d2), _, _)),
    assertion(S2 = skill(slide_press(d1,d2), [stage(_, [d1-_, d2-cs(press_to(d2), prims(position_check, force_to_m), force, _, _, _)])], _)).

test(user_file_clash_reported_with_line, [cleanup(unload_file(File))]) :-
    write_temp("% comment\nfit(A, B) :=> touch(A) >> touch(B).\n", File),
    consult_capturing(File, Errors),
    assertion(Errors = [_]),
    Errors = [E],
    assertion(sub_term(permission_error(modify, skill, fit/2), E)),
    assertion(\+ ( skill_rule(fit(_,_), _, F, _), F == File )).

test(reload_same_file_is_not_a_clash, [cleanup(unload_file(File))]) :-
    write_temp("wobble(D) :=> approach_to(D).\n", File),
    consult_capturing(File, E1),
    consult_capturing(File, E2),
    assertion(E1-E2 == []-[]),
    aggregate_all(count, skill_rule(wobble(_), _, _, _), N),
    assertion(N == 1).

test(user_module_keeps_its_time_limit,
     [cleanup(unload_file(File))]) :-
    % A module file that is not a skill file: its time_limit/2 and
    % skill_target/4 are its own predicates, not skill terms.
    write_temp(":- module(sl_own_limits, [time_limit/2, skill_target/4]).\n\c
                time_limit(job_a, 3).\n\c
                time_limit(job_b, 4.5).\n\c
                skill_target(job_a, x, here, light).\n", File),
    use_module(File, []),
    findall(J-T, sl_own_limits:time_limit(J, T), Limits),
    assertion(Limits == [job_a-3, job_b-4.5]),
    assertion(sl_own_limits:skill_target(job_a, x, here, light)),
    assertion(\+ time_limit_def(job_a, _)),
    assertion(\+ skill_target_def(job_a, _, _, _)).

test(marked_module_file_is_a_skill_file,
     [cleanup(unload_file(File))]) :-
    module_property(skill_lang, file(Lang)),
    format(string(Text),
           ":- module(sl_marked, []).\n\c
            :- use_module(~q).\n\c
            :- skill_file.\n\c
            marked_probe(D) :=> approach_to(D).\n\c
            time_limit(marked_probe(_), 2.0).\n", [Lang]),
    write_temp(Text, File),
    use_module(File, []),
    assertion(skill_rule(marked_probe(_), _, File, 4)),
    assertion(time_limit_def(marked_probe(d1), 2.0)),
    assertion(\+ current_predicate(sl_marked:time_limit/2)).

test(skill_file_outside_loading,
     [error(permission_error(declare, skill_file, directive))]) :-
    skill_file.

:- end_tests(skill_lang).
