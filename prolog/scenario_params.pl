% Generated from crs_py/scenario.py (PARAMETERS) by `make prolog-params`.
% Do not edit: change the table there and regenerate.

:- module(scenario_params,
          [ scenario_param/3
          ]).

%!  scenario_param(?Key, ?Default, ?Type) is nondet.
%
%   The scenario's default of each parameter the knowledge base shares
%   with it, and its knowledge-base type (see knowledge_base:param_ok/3).

scenario_param(clearance_mm, 0.2, positive).
scenario_param(peg_diameter_mm, 10.0, positive).
scenario_param(chamfer_mm, 1.0, nonneg).
scenario_param(hole_depth_mm, 15.0, positive).
scenario_param(pos_error_mm, [2.0, 0.5, 0.0], triple).
scenario_param(approach_side, '+x', side).
scenario_param(friction, 0.3, nonneg).
