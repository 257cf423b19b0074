% VBI2D=DIR octave-cli peer_run.m CASE [SPEED_M_S [X0_M [HISTORY_FILE]]]
% One VBI-2D calculation of bench/peers's CASE (peer_case.m) through
% A02_timed, VBI-2D's A02_Calculations with timers around the solver call
% that bench/peers/run.sh adds (on the path). Prints the peak downward
% mid-span deflection, the seconds of the solver (wall and CPU) and of the
% whole calculation; writes the mid-span history (t, w up) if asked.
args = argv();
vel = []; x0 = [];
if numel(args) > 1, vel = str2double(args{2}); end
if numel(args) > 2 && ~isempty(args{3}), x0 = str2double(args{3}); end
[Veh, Beam, Calc] = peer_case(args{1}, vel, x0);
peer_t_all = tic;
A02_timed;
peer_all_s = toc(peer_t_all);
w_mid = Sol.Beam.Disp.value_xt(Beam.Mesh.Node.at_mid_span, :);
printf('case %s speed %.6g dt %.17g steps %d peak_mid_m %.12e solver_s %.6f solver_cpu_s %.6f all_s %.6f\n', ...
       args{1}, Veh(1).Pos.vel_values(1), Calc.Solver.dt, Calc.Solver.num_t - 1, ...
       -min(w_mid), peer_solver_s, peer_solver_cpu_s, peer_all_s);
if numel(args) > 3
  t = Calc.Solver.t_beam(:);
  dlmwrite(args{4}, [t(1:numel(w_mid)), w_mid(:)], 'precision', '%.17g');
end
