:- module(skill_lang,
          [ op(1200, xfx, :=>),
            op(550, xfy, >>),
            reduce/2,
            reduce_depth_limit/1,
            process_plan/2,
            process_kind/2,
            skill_rule/4,
            rule_where_text/2,
            control_skill_def/6,
            control_skill_where/3,
            skill_goal_def/2,
            skill_target_def/4,
            time_limit_def/2,
            adjustment_skills/1,
            check_direction/1,
            check_mode/1,
            check_state_set/1,
            direction/1,
            flatten_op/3,
            skill_file/0,
            is_skill_file/1
          ]).

/** <module> The skill language: CRS reduction rules and their store

A skill file is Prolog text with these terms (all stored by
term_expansion/2 into a multifile/dynamic store that remembers the file
and line of each term; nothing is added to the loading module):

  - `Head :=> Body.` a reduction rule. Body is a process, a concatenation
    `A >> B` (serial processes) or a product `A * B` (parallel processes);
    `*` (400) binds tighter than `>>` (550).
  - `control_skill(Head, Mode, Initial, Success, Fail).` declares that the
    rule for Head (a product of one position and one force primitive in
    one direction) is a control skill: Mode `position` or `force` (which
    primitive drives the robot), and three sets of `[Force, Position]`
    states.
  - `skill_goal(Head, Alternatives).` the goal of a skill: a list of
    alternatives, each a list `Dir-Set` (all must hold); Set is a list of
    states or `initial(CS)`, `success(CS)`, `fail(CS)` of a control skill
    CS. Default: every direction of the skill's last stage in its success.
  - `skill_target(Head, Dir, Landmark, ForceLevel).` which landmark and
    force level of the knowledge base give the ranges in Dir.
  - `adjustment_skill(CS).` a control skill the executor may run alone in
    one failed direction (tried in the order declared).
  - `time_limit(Head, Seconds).` the time limit of a skill or control
    skill process in simulated (or real) seconds; the scheduler ends the
    task as a failure, the robot holding, when a process runs longer.

Only skill files are expanded. A skill file is a plain Prolog file (no
`:- module` header: how `crs run`, `crs repl`, safe_consult/1 and a plain
consult/1 load the user's skill files), or a module file that declares
itself one with the directive `:- skill_file.` (as skill_base.pl does).
In any other module file the terms above are ordinary clauses, so a
module of the user's may define (and export) its own time_limit/2 or
skill_target/4.

A rule whose head name/arity is already defined by another file raises
`permission_error(modify, skill, Name/Arity)`; so does a rule for a
primitive. Errors are raised during loading and reported by the loader
with file and line.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(fsa).

:- multifile
    rule_decl/4,
    cs_decl/7,
    goal_decl/4,
    target_decl/6,
    limit_decl/4,
    adjust_decl/3.
%!  marked_skill_file(?File) is nondet.
%
%   File declared itself a skill file with skill_file/0.

:- dynamic marked_skill_file/1.

:- dynamic
    rule_decl/4,
    cs_decl/7,
    goal_decl/4,
    target_decl/6,
    limit_decl/4,
    adjust_decl/3.

%!  limit_decl(?Head, ?Seconds, ?File, ?Line) is nondet.
%
%   Stored `time_limit(Head, Seconds)` declarations.

%!  rule_decl(?Head, ?Body, ?File, ?Line) is nondet.
%
%   Stored reduction rule `Head :=> Body` from File at Line.

%!  cs_decl(?Head, ?Mode, ?Initial, ?Success, ?Fail, ?File, ?Line) is nondet.
%
%   Stored control-skill declaration.

%!  goal_decl(?Head, ?Goal, ?File, ?Line) is nondet.
%
%   Stored skill goal declaration.

%!  target_decl(?Head, ?Dir, ?Landmark, ?ForceLevel, ?File, ?Line) is nondet.
%
%   Stored skill target declaration.

%!  adjust_decl(?ControlSkill, ?File, ?Line) is nondet.
%
%   Stored adjustment control skill.

%!  reduce_depth_limit(-Depth) is det.
%
%   Rule applications along one branch beyond which a reduction is taken
%   to loop.

reduce_depth_limit(64).

                 /*******************************
                 *        TERM EXPANSION        *
                 *******************************/


%!  skill_term(@Term) is semidet.
%
%   True if Term is one of the skill-file terms this module stores.

skill_term((_ :=> _)).
skill_term(control_skill(_, _, _, _, _)).
skill_term(skill_goal(_, _)).
skill_term(skill_target(_, _, _, _)).
skill_term(adjustment_skill(_)).
skill_term(time_limit(_, _)).

%!  expand_skill_term(+Term, +File, +Line, -Clause) is det.
%
%   Validate Term and turn it into a clause of the store. Throws on bad
%   input or a clash with another file's definition.

expand_skill_term((Head :=> Body), File, Line, skill_lang:rule_decl(Head, Body, File, Line)) :-
    must_be(callable, Head),
    must_be(nonvar, Body),
    check_not_primitive(Head),
    functor(Head, Name, Arity),
    check_no_clash(rule, Name/Arity, File).
expand_skill_term(control_skill(Head, Mode, I, S, F), File, Line,
                  skill_lang:cs_decl(Head, Mode, I, S, F, File, Line)) :-
    must_be(callable, Head),
    check_not_primitive(Head),
    check_mode(Mode),
    maplist(check_state_set, [I, S, F]),
    functor(Head, Name, Arity),
    check_no_clash(control_skill, Name/Arity, File).
expand_skill_term(skill_goal(Head, Goal), File, Line,
                  skill_lang:goal_decl(Head, Goal, File, Line)) :-
    must_be(callable, Head),
    check_goal_spec(Goal),
    functor(Head, Name, Arity),
    check_no_clash(goal, Name/Arity, File).
expand_skill_term(skill_target(Head, Dir, Landmark, Level), File, Line,
                  skill_lang:target_decl(Head, Dir, Landmark, Level, File, Line)) :-
    must_be(callable, Head),
    must_be(atom, Landmark),
    must_be(atom, Level),
    (   var(Dir)
    ->  true
    ;   check_direction(Dir)
    ).
expand_skill_term(time_limit(Head, Seconds), File, Line,
                  skill_lang:limit_decl(Head, Seconds, File, Line)) :-
    must_be(callable, Head),
    must_be(number, Seconds),
    (   Seconds > 0
    ->  true
    ;   domain_error(positive_time_limit, Seconds)
    ).
expand_skill_term(adjustment_skill(CS), File, Line,
                  skill_lang:adjust_decl(CS, File, Line)) :-
    must_be(callable, CS).

%!  check_no_clash(+What, +PI, +File) is det.
%
%   Throw `permission_error(modify, skill, Name/Arity)` if another file
%   already defines the predicate indicator PI (`Name/Arity`) in the
%   store part What.

check_no_clash(What, Name/Arity, File) :-
    functor(Head, Name, Arity),
    (   stored(What, Head, File2, Line2),
        File2 \== File
    ->  format(atom(Msg), '~w ~w already defined at ~w:~w', [What, Name/Arity, File2, Line2]),
        throw(error(permission_error(modify, skill, Name/Arity), context(skill_lang:(:=>)/2, Msg)))
    ;   true
    ).

%!  stored(?What, ?Head, ?File, ?Line) is nondet.
%
%   Head is stored in the store part What (`rule`, `control_skill` or
%   `goal`) from File at Line.

stored(rule, Head, File, Line) :-
    rule_decl(Head, _, File, Line).
stored(control_skill, Head, File, Line) :-
    cs_decl(Head, _, _, _, _, File, Line).
stored(goal, Head, File, Line) :-
    goal_decl(Head, _, File, Line).

%!  check_not_primitive(+Head) is det.
%
%   Throw `permission_error(modify, primitive, Name/1)` if Head names a
%   built-in control primitive.

check_not_primitive(Head) :-
    functor(Head, Name, Arity),
    (   primitive(Name, _, _)
    ->  throw(error(permission_error(modify, primitive, Name/Arity),
                    context(skill_lang:(:=>)/2, 'control primitives are built in')))
    ;   true
    ).

                 /*******************************
                 *          VALIDATION          *
                 *******************************/

%!  direction(?Dir) is nondet.
%
%   Dir is a task-frame direction: d1 (x), d2 (z, hole axis) or d3 (y).

direction(d1).
direction(d2).
direction(d3).

%!  check_direction(@Dir) is det.
%
%   Throw unless Dir is d1, d2 or d3.

check_direction(Dir) :-
    must_be(atom, Dir),
    (   direction(Dir)
    ->  true
    ;   domain_error(direction, Dir)
    ).

%!  check_mode(@Mode) is det.
%
%   Throw `domain_error(control_mode, Mode)` unless Mode is position|force.

check_mode(Mode) :-
    must_be(atom, Mode),
    (   memberchk(Mode, [position, force])
    ->  true
    ;   domain_error(control_mode, Mode)
    ).

%!  check_state_set(@Set) is det.
%
%   Throw `domain_error(state_set, Set)` unless Set is a list of
%   `[F,P]` with F and P among m, s, l.

check_state_set(Set) :-
    (   is_list(Set),
        maplist(known_pair, Set)
    ->  true
    ;   domain_error(state_set, Set)
    ).

%!  known_pair(@Pair) is semidet.
%
%   True when Pair is a state `[F,P]` with F and P among m, s, l.

known_pair(Pair) :-
    nonvar(Pair),
    Pair = [F,P],
    atom(F), atom(P),
    memberchk(F, [m,s,l]),
    memberchk(P, [m,s,l]).

%!  check_goal_spec(@Goal) is det.
%
%   Throw `domain_error(skill_goal, Goal)` unless Goal is a list of
%   alternatives, each a list of `Dir-Set`.

check_goal_spec(Goal) :-
    (   is_list(Goal),
        Goal \== [],
        maplist(goal_alternative, Goal)
    ->  true
    ;   domain_error(skill_goal, Goal)
    ).

%!  goal_alternative(@Alt) is semidet.
%
%   True when Alt is a non-empty list of goal items (goal_item/1).

goal_alternative(Alt) :-
    is_list(Alt),
    Alt \== [],
    maplist(goal_item, Alt).

%!  goal_item(@Item) is semidet.
%
%   True when Item is `Dir-Spec` with Spec a list of states or
%   `initial(CS)`, `success(CS)` or `fail(CS)` of a control skill CS.

goal_item(Item) :-
    nonvar(Item),
    Item = _-Spec,
    nonvar(Spec),
    (   is_list(Spec)
    ->  maplist(known_pair, Spec)
    ;   Spec =.. [Which, CS],
        memberchk(Which, [initial, success, fail]),
        callable(CS)
    ).

                 /*******************************
                 *            LOOKUP            *
                 *******************************/

%!  skill_rule(?Head, ?Body, ?File, ?Line) is nondet.
%
%   A stored reduction rule.

skill_rule(Head, Body, File, Line) :-
    rule_decl(Head, Body, File, Line).

%!  control_skill_def(+CS, -Mode, -Initial, -Success, -Fail, -Prims) is semidet.
%
%   CS is a declared control skill whose rule reduces to one position and
%   one force primitive in the same direction; Prims is
%   `prims(PosPrim, ForcePrim)`. Fails if CS is not declared a control
%   skill; throws `domain_error(control_skill_product, Body)` if its rule
%   is not such a product, `existence_error(skill, CS)` if it has no rule.

control_skill_def(CS, Mode, Initial, Success, Fail, prims(Pos, Force)) :-
    once(cs_decl(CS, Mode, Initial, Success, Fail, _, _)),
    (   once(rule_decl(CS, Body, _, _))
    ->  true
    ;   existence_error(skill, CS)
    ),
    (   primitive_pair(Body, Pos, Force, _Dir)
    ->  true
    ;   domain_error(control_skill_product, Body)
    ).

%!  control_skill_where(+CS, -Dir, -Where) is det.
%
%   Dir is the direction of control skill CS (from its primitives) and
%   Where `File:Line` of its rule.

control_skill_where(CS, Dir, File:Line) :-
    once(rule_decl(CS, Body, File, Line)),
    primitive_pair(Body, _, _, Dir).

%!  primitive_pair(+Body, -PosPrim, -ForcePrim, -Dir) is semidet.
%
%   True when Body is the product `A * B` of one position and one force
%   primitive (in either order) in the same direction Dir.

primitive_pair(A * B, Pos, Force, Dir) :-
    prim_call(A, QA, PA, DA),
    prim_call(B, QB, PB, DB),
    DA == DB,
    Dir = DA,
    (   QA == position, QB == force
    ->  Pos = PA, Force = PB
    ;   QA == force, QB == position
    ->  Pos = PB, Force = PA
    ).

%!  prim_call(+Call, -Quantity, -Prim, -Dir) is semidet.
%
%   True when Call is `Prim(Dir)` for a control primitive Prim of
%   Quantity (`position` or `force`); Dir may be unbound.

prim_call(Call, Quantity, Prim, Dir) :-
    compound(Call),
    Call =.. [Prim, Dir],
    primitive(Prim, Quantity, _).

%!  skill_goal_def(+Skill, -Goal) is semidet.
%
%   The declared goal of Skill, with set specs resolved to state lists:
%   a list of alternatives, each a list `Dir-States`.

skill_goal_def(Skill, Goal) :-
    once(goal_decl(Skill, Spec, _, _)),
    maplist(resolve_alternative, Spec, Goal).

%!  resolve_alternative(+Alt, -Resolved) is det.
%
%   Resolve every item of a goal alternative (resolve_item/2).

resolve_alternative(Alt, Resolved) :-
    maplist(resolve_item, Alt, Resolved).

%!  resolve_item(+Item, -Resolved) is det.
%
%   Resolve the goal item `Dir-Spec` to `Dir-States`: a list Spec stays,
%   `initial(CS)`, `success(CS)` or `fail(CS)` becomes that set of the
%   control skill CS.
%
%   @error existence_error(control_skill, CS) if CS is not one

resolve_item(Dir-Spec, Dir-States) :-
    (   is_list(Spec)
    ->  States = Spec
    ;   Spec =.. [Which, CS],
        (   control_skill_def(CS, _, I, S, F, _)
        ->  true
        ;   existence_error(control_skill, CS)
        ),
        set_by_name(Which, I, S, F, States)
    ).

%!  set_by_name(+Which, +Initial, +Success, +Fail, -Set) is det.
%
%   Set is the one of Initial, Success and Fail that Which names.

set_by_name(initial, I, _, _, I).
set_by_name(success, _, S, _, S).
set_by_name(fail, _, _, F, F).

%!  skill_target_def(+Skill, ?Dir, -Landmark, -ForceLevel) is nondet.
%
%   The declared landmark and force level of Skill in Dir.

skill_target_def(Skill, Dir, Landmark, Level) :-
    target_decl(Skill, Dir, Landmark, Level, _, _).

%!  time_limit_def(+Process, -Seconds) is semidet.
%
%   The declared time limit of Process (a skill or control skill), the
%   first `time_limit/2` whose head unifies with it.

time_limit_def(Process, Seconds) :-
    once(limit_decl(Process, Seconds, _, _)).

%!  adjustment_skills(-List) is det.
%
%   Names (functor/arity) of the adjustment control skills in declared
%   order, e.g. `[approach_to/1, touch_to/1]`.

adjustment_skills(List) :-
    findall(N/A, ( adjust_decl(CS, _, _), functor(CS, N, A) ), List0),
    list_to_set(List0, List).

                 /*******************************
                 *           REDUCTION          *
                 *******************************/

%!  reduce(+Process, -Tree) is det.
%
%   Reduce Process against the skill base into a tree
%   `node(Process, Kind, Where, Children)`. Kind is `task`, `skill`,
%   `concatenation`, `product`, `control_skill` or `primitive`; Where is
%   `File:Line` of the rule used or `builtin`/`none`.
%
%   @error existence_error(skill, P) if P has no rule
%   @error resource_error(reduction_depth) if a rule reduces forever

reduce(Process, Tree) :-
    must_be(callable, Process),
    reduce_body(Process, 0, [], Tree, _Level).

%!  reduce(+P, +Depth, +Chain, -Tree, -Level) is det.
%
%   Reduce the named process or primitive call P at rule depth Depth;
%   Chain lists the processes reduced above P, innermost first. Level is
%   0 for primitives, 1 for a stage, 2 for a skill, 3 for a task.
%
%   @error existence_error(skill, P) if P has no rule
%   @error resource_error(reduction_depth) past reduce_depth_limit/1

reduce(P, Depth, Chain, Tree, Level) :-
    reduce_depth_limit(Max),
    (   Depth > Max
    ->  loop_error(P, Chain, Max)
    ;   true
    ),
    (   prim_call(P, _, _, Dir)
    ->  check_prim_dir(P, Dir),
        Tree = node(P, primitive, builtin, []),
        Level = 0
    ;   once(rule_decl(P, Body, File, Line))
    ->  check_bound_body(P, Body, File, Line),
        Depth1 is Depth + 1,
        reduce_body(Body, Depth1, [P|Chain], BodyTree, BodyLevel),
        named_kind(P, Body, BodyLevel, Kind, Level),
        Tree = node(P, Kind, File:Line, [BodyTree])
    ;   existence_error(skill, P)
    ).

%!  check_bound_body(+P, +Body, +File, +Line) is det.
%
%   A ground process P must reduce to a ground Body: a rule whose body
%   has a variable that its head does not bind (`bad :=> touch(D).`)
%   gives no direction to run in.
%
%   @error instantiation_error, the message naming P and File:Line

check_bound_body(P, Body, File, Line) :-
    (   ground(P), \+ ground(Body)
    ->  functor(P, N, A),
        shown_term(Body, BodyText),
        format(atom(Msg), 'skill ~q (rule ~w/~w at ~w:~w): its body ~w has unbound variables: every process needs its directions',
               [P, N, A, File, Line, BodyText]),
        throw(error(instantiation_error, context(skill_lang:reduce/2, Msg)))
    ;   true
    ).

%!  shown_term(+Term, -Text) is det.
%
%   Text (an atom) is Term written quoted with its variables as `_`.

shown_term(Term, Text) :-
    copy_term(Term, Copy),
    numbervars(Copy, 0, _, [singletons(true)]),
    format(atom(Text), '~W', [Copy, [quoted(true), numbervars(true)]]).

%!  rule_where_text(+Process, -Text) is det.
%
%   Text (an atom) names the rule of Process and where it is:
%   `rule touch/1 at File:Line`, or `no rule` when it has none.

rule_where_text(Process, Text) :-
    (   callable(Process),
        functor(Process, N, A),
        functor(Gen, N, A),
        once(rule_decl(Gen, _, File, Line))
    ->  format(atom(Text), 'rule ~w/~w at ~w:~w', [N, A, File, Line])
    ;   Text = 'no rule'
    ).

%!  check_prim_dir(+P, @Dir) is det.
%
%   Throw `domain_error(direction, Dir)` unless the direction Dir of the
%   primitive call P is unbound or one of d1, d2, d3.

check_prim_dir(P, Dir) :-
    (   var(Dir)
    ->  true
    ;   atom(Dir), direction(Dir)
    ->  true
    ;   throw(error(domain_error(direction, Dir), context(skill_lang:reduce/2, P)))
    ).

%!  reduce_body(+Body, +Depth, +Chain, -Tree, -Level) is det.
%
%   Reduce a rule body (or a process): a concatenation `>>` (Level 2 if
%   its elements are stages, else 3), a product `*` (product_level/3) or
%   a named process (reduce/5).
%
%   @error instantiation_error if Body is unbound
%   @error domain_error(product_of_control_skills, Body) for a product
%          of skills

reduce_body(Body, Depth, Chain, Tree, Level) :-
    (   var(Body)
    ->  instantiation_error(Body)
    ;   Body = (_ >> _)
    ->  flatten_op(>>, Body, Elems),
        maplist(reduce_elem(Depth, Chain), Elems, Trees, Levels),
        max_list(Levels, Max),
        (   Max =< 1
        ->  Level = 2
        ;   Level = 3
        ),
        Tree = node(Body, concatenation, none, Trees)
    ;   Body = (_ * _)
    ->  flatten_op(*, Body, Elems),
        maplist(reduce_elem(Depth, Chain), Elems, Trees, Levels),
        max_list(Levels, Max),
        (   Max =< 1
        ->  true
        ;   throw(error(domain_error(product_of_control_skills, Body),
                        context(skill_lang:reduce/2,
                                'a product (*) combines primitives or control skills, not skills')))
        ),
        product_level(Body, Levels, Level),
        Tree = node(Body, product, none, Trees)
    ;   reduce(Body, Depth, Chain, Tree, Level)
    ).

%!  reduce_elem(+Depth, +Chain, +Elem, -Tree, -Level) is det.
%
%   reduce_body/5 with the element last but two, for maplist/5.

reduce_elem(Depth, Chain, Elem, Tree, Level) :-
    reduce_body(Elem, Depth, Chain, Tree, Level).

%!  product_level(+Body, +Levels, -Level) is det.
%
%   Level of the product Body from the Levels of its factors: 0 for a
%   product of primitives, 1 for a product of control skills.
%
%   @error domain_error(product_of_control_skills, Body) if it mixes
%          primitives and control skills

product_level(Body, Levels, Level) :-
    (   maplist(==(0), Levels)
    ->  Level = 0                       % product of primitives: needs a declaration
    ;   memberchk(0, Levels)
    ->  throw(error(domain_error(product_of_control_skills, Body),
                    context(skill_lang:reduce/2,
                            'a product mixes primitives and control skills')))
    ;   Level = 1
    ).

%!  named_kind(+P, +Body, +BodyLevel, -Kind, -Level) is det.
%
%   Kind and level of a named process P whose rule body has BodyLevel
%   (0 primitives, 1 a stage, 2 a skill, 3 a task).

named_kind(P, Body, BodyLevel, Kind, Level) :-
    (   once(cs_decl(P, _, _, _, _, _, _))
    ->  (   primitive_pair(Body, _, _, _)
        ->  Kind = control_skill,
            Level = 1
        ;   throw(error(domain_error(control_skill_product, Body),
                        context(skill_lang:reduce/2,
                                'a control skill is one position and one force primitive in one direction')))
        )
    ;   BodyLevel =:= 0
    ->  (   Body = (_ * _)
        ->  throw(error(existence_error(control_skill, P),
                        context(skill_lang:reduce/2,
                                'a product of primitives needs a control_skill/5 declaration')))
        ;   Kind = primitive,           % an alias of a primitive
            Level = 0
        )
    ;   BodyLevel =:= 3
    ->  Kind = task,
        Level = 3
    ;   Kind = skill,
        Level = BodyLevel
    ).

%!  loop_error(+P, +Chain, +Max) is det.
%
%   Throw `resource_error(reduction_depth)` with a message naming the
%   root process, the depth limit Max and the first processes of the
%   reduction path.

loop_error(P, Chain, Max) :-
    reverse([P|Chain], Path0),
    (   length(Path0, N), N > 6
    ->  length(Shown, 6), append(Shown, _, Path0), append(Shown, ['...'], Path)
    ;   Path = Path0
    ),
    atomic_list_concat_terms(Path, ' -> ', PathText),
    last(Chain, Root),
    looping_process(Path0, Looping),
    rule_where_text(Looping, Where),
    format(atom(Msg), 'skill ~q reduces forever (~q repeats, ~w): depth limit ~w exceeded (~w)',
           [Root, Looping, Where, Max, PathText]),
    throw(error(resource_error(reduction_depth), context(skill_lang:reduce/2, Msg))).

%!  looping_process(+Path, -P) is det.
%
%   P is the first process of the reduction Path (root first) whose name
%   and arity come again later in it: the rule that loops.

looping_process(Path, P) :-
    (   append(_, [P|Later], Path),
        functor(P, N, A),
        functor(G, N, A),
        memberchk(G, Later)
    ->  true
    ;   Path = [P|_]
    ).

%!  atomic_list_concat_terms(+Terms, +Sep, -Text) is det.
%
%   Text (an atom) is the quoted texts of Terms joined by Sep.

atomic_list_concat_terms(Terms, Sep, Text) :-
    maplist(term_text, Terms, Texts),
    atomic_list_concat(Texts, Sep, Text).

%!  term_text(+Term, -Text) is det.
%
%   Text (an atom) is Term written quoted.

term_text(T, A) :-
    format(atom(A), '~q', [T]).

%!  flatten_op(+Op, +Term, -Elems) is det.
%
%   Elems are the operands of a chain of binary Op (either associativity).

flatten_op(Op, Term, Elems) :-
    (   compound(Term),
        compound_name_arity(Term, Op, 2)
    ->  arg(1, Term, A),
        arg(2, Term, B),
        flatten_op(Op, A, EA),
        flatten_op(Op, B, EB),
        append(EA, EB, Elems)
    ;   Elems = [Term]
    ).

%!  process_kind(+Process, -Kind) is det.
%
%   Kind of Process as reduce/2 labels its root.

process_kind(Process, Kind) :-
    reduce(Process, node(_, Kind, _, _)).

                 /*******************************
                 *             PLAN             *
                 *******************************/

%!  process_plan(+Process, -Plan) is det.
%
%   The executable plan of Process: `task(Process, Skills)` with Skills a
%   list of `skill(Name, Stages, Goal)`; Stages a list of
%   `stage(Label, Dirs)`, Dirs a list of
%   `Dir-cs(CS, prims(Pos,Force), Mode, Initial, Success, Fail)` in
%   distinct directions; Goal a list of alternatives, each a list of
%   `Dir-States`. A one-stage process is a one-skill task.
%
%   @error instantiation_error if Process is not ground (the message
%          names it and its rule's file:line)

process_plan(Process, task(Process, Skills)) :-
    (   ground(Process)
    ->  true
    ;   rule_where_text(Process, Where),
        shown_term(Process, ProcessText),
        format(atom(Msg), 'task ~w has unbound variables (~w): give every argument, e.g. a direction d1, d2 or d3',
               [ProcessText, Where]),
        throw(error(instantiation_error, context(skill_lang:process_plan/2, Msg)))
    ),
    reduce(Process, Tree),
    tree_skills(Tree, Skills).

%!  tree_skills(+Tree, -Skills) is det.
%
%   The skills `skill(Name, Stages, Goal)` of the reduction tree Tree in
%   order: one skill for a tree of level 2 or less, else the skills of
%   its elements.

tree_skills(Tree, Skills) :-
    tree_level(Tree, Level),
    (   Level =< 2
    ->  tree_skill(Tree, Skill),
        Skills = [Skill]
    ;   Tree = node(_, task, _, [Body])
    ->  tree_skills(Body, Skills)
    ;   Tree = node(_, concatenation, _, Elems)
    ->  maplist(tree_skills, Elems, Nested),
        append(Nested, Skills)
    ;   Tree = node(_, skill, _, [Body])
    ->  tree_skills(Body, Skills)
    ).

%!  tree_level(+Tree, -Level) is det.
%
%   The level of the reduction tree Tree: 0 a primitive, 1 a stage, 2 a
%   skill, 3 a task.

tree_level(node(_, Kind, _, Children), Level) :-
    (   Kind == primitive
    ->  Level = 0
    ;   Kind == control_skill
    ->  Level = 1
    ;   Kind == task
    ->  Level = 3
    ;   Kind == concatenation
    ->  maplist(tree_level, Children, Ls),
        max_list(Ls, Max),
        (   Max =< 1 -> Level = 2 ; Level = 3 )
    ;   Kind == product
    ->  Level = 1
    ;   Children = [Body],
        tree_level(Body, Level)
    ).

%!  tree_skill(+Tree, -Skill) is det.
%
%   The skill `skill(Name, Stages, Goal)` of a reduction tree of level 2
%   or less: its goal is the declared one (skill_goal_def/2), else every
%   direction of the last stage in its success set.
%
%   @error domain_error(skill, Name) if the tree has no stage

tree_skill(Tree, skill(Name, Stages, Goal)) :-
    Tree = node(Name, _, _, _),
    tree_stages(Tree, Stages),
    (   Stages == []
    ->  domain_error(skill, Name)
    ;   true
    ),
    (   skill_goal_def(Name, Goal0)
    ->  Goal = Goal0
    ;   last(Stages, stage(_, Dirs)),
        maplist(success_item, Dirs, Alt),
        Goal = [Alt]
    ).

%!  success_item(+Entry, -Item) is det.
%
%   The goal item `Dir-Success` of a control-skill entry.

success_item(Dir-cs(_, _, _, _, Success, _), Dir-Success).

%!  tree_stages(+Tree, -Stages) is det.
%
%   The stages `stage(Label, Dirs)` of the reduction tree Tree in order:
%   a control skill or a product is one stage.
%
%   @error domain_error(stage, P) for a bare primitive

tree_stages(node(P, Kind, _, Children), Stages) :-
    (   Kind == control_skill
    ->  cs_entry(P, Entry),
        Stages = [stage(P, [Entry])]
    ;   Kind == product
    ->  maplist(tree_stages, Children, Nested),
        append(Nested, Flat),
        stages_product(P, Flat, Stage),
        Stages = [Stage]
    ;   Kind == concatenation
    ->  maplist(tree_stages, Children, Nested),
        append(Nested, Stages)
    ;   Kind == primitive
    ->  domain_error(stage, P)
    ;   Children = [Body],
        tree_stages(Body, Stages)
    ).

%!  stages_product(+Label, +Stages, -Stage) is det.
%
%   The one stage Label of a product whose factors give the stages
%   Stages: it holds the entries of all of them.
%
%   @error domain_error(product_of_control_skills, Label) if an element
%          of Stages is not a stage
%   @error domain_error(distinct_directions, Label) if two entries share
%          a direction

stages_product(Label, Stages, stage(Label, Dirs)) :-
    (   maplist(single_stage_dirs, Stages, DirLists)
    ->  append(DirLists, Dirs)
    ;   domain_error(product_of_control_skills, Label)
    ),
    pairs_keys(Dirs, Ds),
    (   sort(Ds, Sorted), length(Sorted, N), length(Ds, N)
    ->  true
    ;   throw(error(domain_error(distinct_directions, Label),
                    context(skill_lang:process_plan/2,
                            'a product across directions needs one control skill per direction')))
    ).

%!  single_stage_dirs(+Stage, -Dirs) is semidet.
%
%   Dirs are the control-skill entries of `stage(Label, Dirs)`.

single_stage_dirs(stage(_, Dirs), Dirs).

%!  cs_entry(+CS, -Entry) is det.
%
%   The entry `Dir-cs(CS, Prims, Mode, Initial, Success, Fail)` of the
%   control skill CS in its direction.
%
%   @error instantiation_error if CS has no bound direction
%   @error domain_error(direction, Dir)

cs_entry(CS, Dir-cs(CS, Prims, Mode, I, S, F)) :-
    control_skill_def(CS, Mode, I, S, F, Prims),
    control_skill_where(CS, Dir, _),
    (   var(Dir)
    ->  throw(error(instantiation_error, context(skill_lang:process_plan/2,
                                                 CS)))
    ;   check_direction(Dir)
    ).

                 /*******************************
                 *   HOOK (last: it expands     *
                 *   every later loaded term)   *
                 *******************************/

%!  skill_file is det.
%
%   Directive `:- skill_file.`: the file being loaded is a skill file
%   even though it is a module file (see the module header), so its
%   skill-language terms are stored.
%
%   @error permission_error(declare, skill_file, directive) unless called
%          while a file is being loaded

skill_file :-
    (   prolog_load_context(source, File)
    ->  (   marked_skill_file(File)
        ->  true
        ;   assertz(marked_skill_file(File))
        )
    ;   permission_error(declare, skill_file, directive)
    ).

%!  is_skill_file(+Module) is semidet.
%
%   True while loading a skill file into Module: a file marked with
%   skill_file/0, or a plain (non-module) file. A module file is one
%   whose source file is the file Module was defined in.

is_skill_file(Module) :-
    prolog_load_context(source, Source),
    (   marked_skill_file(Source)
    ->  true
    ;   \+ module_property(Module, file(Source))
    ).

%!  system:term_expansion(+Term, -Clause) is semidet.
%
%   Store skill-file terms (see the module header) with their file and
%   line, in skill files only (is_skill_file/1). Defined last so that
%   this file itself is read unexpanded.

:- multifile system:term_expansion/2.

system:term_expansion(Term, Clause) :-
    nonvar(Term),
    skill_term(Term),
    prolog_load_context(module, Module),
    is_skill_file(Module),
    source_location(File, Line),
    catch(expand_skill_term(Term, File, Line, Clause), Error,
          rethrow_with_context(Error)).

%!  rethrow_with_context(+Error) is det.
%
%   Rethrow Error; an ISO error term with an unbound context (from
%   library(error)) gets `context(skill_lang:load_skill_file/1, _)`, so a
%   loader's message hook never mistakes the unbound context for a
%   `file(...)` or `stream(...)` position.

rethrow_with_context(Error) :-
    (   nonvar(Error),
        Error = error(Formal, Context),
        var(Context)
    ->  throw(error(Formal, context(skill_lang:load_skill_file/1, _)))
    ;   throw(Error)
    ).
