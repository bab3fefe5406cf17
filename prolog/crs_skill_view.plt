:- use_module(crs_skill_view).
:- use_module(skill_base).
:- use_module(library(http/json)).

:- begin_tests(crs_skill_view).

json(Atom, Dict) :- atom_json_dict(Atom, Dict, []).

test(reduce_json_file_line) :-
    crs_reduce_json(peg_in_hole, J),
    json(J, D),
    assertion(D.kind == "task"),
    assertion(sub_string(D.file, _, _, 0, "skill_base.pl")),
    assertion(integer(D.line)),
    [C] = D.children,
    assertion(C.kind == "concatenation"),
    length(C.children, 3).

test(reduce_syntax_error, [error(syntax_error(_), _)]) :-
    crs_reduce_json('touch(d2', _).

test(catalog_lists_every_kind_with_file_and_line) :-
    crs_catalog_json(J),
    json(J, L),
    forall(member(K-N, ["task"-"peg_in_hole", "skill"-"touch", "control_skill"-"approach_to",
                        "primitive"-"force_check"]),
           ( member(E, L), get_dict(name, E, N), !,
             get_dict(kind, E, K1), get_dict(line, E, Line), get_dict(file, E, File),
             assertion(K1 == K),
             assertion(Line > 0),
             assertion(sub_string(File, _, _, 0, ".pl")) )),
    aggregate_all(count, (member(E, L), get_dict(kind, E, "primitive")), NP),
    assertion(NP =:= 8).

:- end_tests(crs_skill_view).
