:- module(crs_skill_view,
          [ crs_reduce_json/2,
            crs_catalog_json/1,
            crs_catalog/1
          ]).

/** <module> JSON views of the skill base for the Python bridge

The reduction tree of a task (crs_reduce_json/2, for `crs reduce`) and the
catalog of everything a task can be made of, rules and primitives with
their file and line (crs_catalog_json/1, for `crs list` and the REPL).
*/

:- use_module(library(apply)).
:- use_module(fsa, [primitive/3]).
:- use_module(skill_lang, [reduce/2, skill_rule/4]).
:- use_module(crs_text).

%!  crs_reduce_json(+TaskText, -Json) is det.
%
%   JSON text of the reduction tree of TaskText: nested objects
%   {process, kind, file, line, children}; file/line are null for nodes
%   that use no rule.

crs_reduce_json(TaskText, Json) :-
    crs_parse_process(TaskText, Process),
    reduce(Process, Tree),
    tree_json(Tree, Dict),
    json_text(Dict, Json).

%!  tree_json(+Tree, -Dict) is det.
%
%   Dict `{process, kind, file, line, children}` of the reduction tree
%   `node(Process, Kind, Where, Children)`, recursively; file and line are
%   null when Where is not `File:Line`.

tree_json(node(P, Kind, Where, Children), Dict) :-
    term_text(P, PT),
    (   Where = File:Line
    ->  true
    ;   File = null, Line = null
    ),
    maplist(tree_json, Children, CJ),
    Dict = _{process: PT, kind: Kind, file: File, line: Line, children: CJ}.


%!  crs_catalog_json(-Json) is det.
%
%   JSON text listing everything a task can be made of, in load order:
%   every stored rule (kind `task`, `skill`, `control_skill` or `rule`)
%   and every primitive (kind `primitive`), each as
%   `{name, kind, head, body, file, line}`. Name is the functor, Head the
%   head with its arguments as variables (`touch(A)`); a primitive's Body
%   is its quantity and target, e.g. `position to s`, `force check`.

crs_catalog_json(Json) :-
    crs_catalog(List),
    json_text(List, Json).

%!  crs_catalog(-Entries) is det.
%
%   The entries of crs_catalog_json/1 as a list of dicts.

crs_catalog(Entries) :-
    findall(E, catalog_entry(E), Entries).

%!  catalog_entry(-Entry) is nondet.
%
%   One entry of crs_catalog_json/1: the rules first, then the primitives.

catalog_entry(_{name: N, kind: K, head: HT, body: BT, file: F, line: L}) :-
    skill_rule(H, B, F, L),
    functor(H, N, _),
    copy_term(H-B, H1-B1),
    numbervars(H1-B1, 0, _),
    term_text(H1, HT),
    term_text(B1, BT),
    rule_kind(H, K).
catalog_entry(_{name: N, kind: primitive, head: N, body: BT, file: F, line: L}) :-
    clause(fsa:primitive(N, Q, T), true, Ref),
    (   T == check
    ->  format(string(BT), "~w check", [Q])
    ;   format(string(BT), "~w to ~w", [Q, T])
    ),
    (   clause_property(Ref, file(F0))
    ->  F = F0
    ;   F = ''
    ),
    (   clause_property(Ref, line_count(L0))
    ->  L = L0
    ;   L = 0
    ).

%!  rule_kind(+Head, -Kind) is det.
%
%   Kind of the root node that reduce/2 gives for a copy of rule head
%   Head with its variables bound to d1, d2, d3 in order; `rule` when that
%   reduction fails or raises.

rule_kind(H, K) :-
    copy_term(H, H1),
    term_variables(H1, Vs),
    bind_dirs(Vs, [d1, d2, d3]),
    (   catch(reduce(H1, node(_, K0, _, _)), _, fail)
    ->  K = K0
    ;   K = rule
    ).

%!  bind_dirs(+Vars, +Dirs) is det.
%
%   Bind the variables of the list Vars, in order, to the directions
%   Dirs; variables beyond the last direction stay unbound.

bind_dirs([], _).
bind_dirs([V|Vs], [D|Ds]) :-
    !,
    V = D,
    bind_dirs(Vs, Ds).
bind_dirs([_|Vs], []) :-
    bind_dirs(Vs, []).
