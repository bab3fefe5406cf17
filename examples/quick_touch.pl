% A user skill file with time limits: touch down, but give the force-mode
% part only 0.2 s (too little: the task ends with timeout(touch_to(d2))).
%
%   crs run quick_touch examples/quick_touch.pl

quick_touch :=> touch(d2).
time_limit(touch_to(_), 0.2).
