function [Veh, Beam, Calc] = peer_case(name, vel, x0)
% The inputs of VBI-2D (github.com/DanielCanteroNTNU/VBI-2D) for the cases
% of bench/peers/*.json: the values of its verification script V02 and its
% example script A01; plotting and progress messages off, and on request
% another speed vel (m/s) or start position x0 (m). Written for vbi's
% bench/peers, not part of VBI-2D.
Veh = struct(); Beam = struct(); Calc = struct();
switch name
  case 'v01'   % V02 "SprungVeh": ramp, damping, acceleration off
    Veh(1).Model.type = 'Sprung_mass';
    Veh(1).Prop.mGj = 5750; Veh(1).Prop.kTk = 1595e3; Veh(1).Prop.cTk = 0;
    Veh(1).Pos.x0 = 0; Veh(1).Pos.vel = 25;
    Beam.Prop.type = 'Y'; Beam.Prop.Lb = 25; Beam.Prop.damp_per = 0;
    Beam.Mesh.Ele.num = 60;
  case {'a01', 'force'}   % A01 beam; the commented 5-axle Vehicle_2A3 of A01
    if strcmp(name, 'a01')
      Veh(1).Model.type = 'Vehicle_2A3';
      Veh(1).Prop.mBi = [4500, 31450];
      Veh(1).Prop.IBi = [4604, 16302];
      Veh(1).Prop.kSj = [400,1000,750,750,750]*1e3;
      Veh(1).Prop.cSj = [1,1,1,1,1]*1e3;
      Veh(1).Prop.mGj = [700,1100,750,750,750];
      Veh(1).Prop.kTk = [1750,3500,3500,3500,3500]*1e3;
      Veh(1).Prop.cTk = [1,1,1,1,1]*1e4;
      Veh(1).Prop.ai = [0, 6.15];
      Veh(1).Prop.bi = 2.15;
      Veh(1).Prop.dj = [-0.5, 2.5, 1.8, 2.9, 4];
    else   % A01's active sprung mass, VBI off: a constant moving force m g
      Veh(1).Model.type = 'Sprung_mass';
      Veh(1).Prop.mGj = 1e3; Veh(1).Prop.kTk = 1e6; Veh(1).Prop.cTk = 1e4;
      Calc.Opt.VBI = 0;
    end
    Veh(1).Pos.x0 = -10; Veh(1).Pos.vel = 20;
    Beam.Prop.Lb = 25; Beam.Prop.rho = 18358; Beam.Prop.E = 3.5e10;
    Beam.Prop.I = 1.3901; Beam.Prop.damp_per = 3;
    Beam.Mesh.Ele.num = 40;
  otherwise
    error('peer_case: unknown case %s', name);
end
if nargin > 1 && ~isempty(vel)
  Veh(1).Pos.vel = vel;
end
if nargin > 2 && ~isempty(x0)
  Veh(1).Pos.x0 = x0;
end
Beam.BC.loc = [0, Beam.Prop.Lb]; Beam.BC.vert_stiff = [Inf, Inf];
Beam.BC.rot_stiff = [0, 0];
Calc.Profile.type = 0;                 % smooth
Calc.Solver.max_accurate_frq = 500;    % VBI-2D's examples: 1000 steps/s
Calc.Opt.verbose = 0;
Calc.Opt.show_progress_every_s = 1e6;
Veh(1).Model.function_path = fullfile(getenv('VBI2D'), 'Vehicle_equations');
end
