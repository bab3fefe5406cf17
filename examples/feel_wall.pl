% A user skill file: feel the hole's side wall along d1 once the shaft is in.
%
%   crs run peg_and_feel examples/feel_wall.pl
%   crs repl examples/feel_wall.pl      then   ?- run(peg_and_feel, R).
%
% feel_wall(D) is a new skill made of built-in control skills: approach the
% hole-edge range along D in position mode, then press along -D in force mode
% until the butting force is reached (the shaft leans on the hole wall).

feel_wall(D) :=> approach_to(D) >> touch_to(D).
skill_target(feel_wall(D), D, hole_edge, butting).

peg_and_feel :=> touch(d2) >> fit(d1, d2) >> insert(d2) >> feel_wall(d1).
