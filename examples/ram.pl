% A deliberately bad skill: drive the shaft in position mode toward the hole
% bottom while it is still beside the hole, with no fail set, so nothing in
% the skill stops it when the shaft meets the surface. The Robot process's
% force limit must stop it.
%
%   crs run ram examples/ram.pl      (exits 1 with reason force_limit)

blind_to(D) :=> position_to_s(D) * force_check(D).
control_skill(blind_to(_), position,
              [[l,m],[s,m],[m,m]],
              [[l,s],[s,s],[m,s]],
              []).

ram :=> blind_to(d2).
skill_target(ram, d2, hole_bottom, contact).
