% VBI2D=DIR octave-cli peer_scan.m CASE FROM TO STEP (m/s)
% bench/peers's CASE at each speed FROM:STEP:TO, one after another in one
% process, as peer_run.m does once; prints each speed's peak, time step and
% solver seconds, then the sums.
args = argv();
speeds = str2double(args{2}):str2double(args{4}):str2double(args{3});
peer_t_loop = tic; peer_solver_sum = 0;
for peer_v = speeds
  clear Sol;
  [Veh, Beam, Calc] = peer_case(args{1}, peer_v);
  A02_timed;
  peer_solver_sum = peer_solver_sum + peer_solver_s;
  printf('speed %.6g dt %.17g peak_mid_m %.12e solver_s %.6f\n', peer_v, ...
         Calc.Solver.dt, -min(Sol.Beam.Disp.value_xt(Beam.Mesh.Node.at_mid_span, :)), ...
         peer_solver_s);
end
printf('scan %s speeds %d solver_s %.6f loop_s %.6f\n', args{1}, numel(speeds), ...
       peer_solver_sum, toc(peer_t_loop));
