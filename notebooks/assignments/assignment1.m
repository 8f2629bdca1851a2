% JointLang recording of arm 'two_link_planar': 31 samples, dt = 0.1 s.
% t: time (s); pos, vel, acc: one column per joint (degrees for revolute joints,
% cm for prismatic ones; per s and per s^2); hand: x y z (cm).
% Runs in MATLAB and GNU Octave; the plots are skipped when no graphics toolkit is available.
t = [
0
0.10000000000000001
0.20000000000000001
0.30000000000000004
0.40000000000000002
0.5
0.60000000000000009
0.70000000000000007
0.80000000000000004
0.90000000000000002
1
1.1000000000000001
1.2000000000000002
1.3
1.4000000000000001
1.5
1.6000000000000001
1.7000000000000002
1.8
1.9000000000000001
2
2.1000000000000001
2.2000000000000002
2.3000000000000003
2.4000000000000004
2.5
2.6000000000000001
2.7000000000000002
2.8000000000000003
2.9000000000000004
3
];

pos = [
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
0 180
];

vel = [
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
];

acc = [
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
0 0
];

hand = [
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
0 0 0
];

joint_names = {'Joint 1 (shoulder)', 'Joint 2 (elbow)'};
joint_units = {'deg', 'deg'};

jl_can_plot = usejava('awt') || ~isempty(getenv('DISPLAY'));
if exist('OCTAVE_VERSION', 'builtin')
  jl_can_plot = ~isempty(available_graphics_toolkits()) && ~isempty(getenv('DISPLAY'));
end
if jl_can_plot
  try
    for j = 1:size(pos, 2)
      figure;
      plot(t, pos(:, j), 'r', t, vel(:, j), 'b', t, acc(:, j), 'g');
      title(joint_names{j}, 'Interpreter', 'none');
      xlabel('time (s)');
      u = joint_units{j};
      ylabel([u ', ' u '/s, ' u '/s^2']);
      legend('position', 'velocity', 'acceleration');
      grid on;
    end
    figure;
    plot(hand(:, 1), hand(:, 2), '.-');
    axis equal;
    title('Hand trace of two_link_planar', 'Interpreter', 'none');
    xlabel('x (cm)');
    ylabel('y (cm)');
  catch jl_err
    disp(['plots skipped: ' jl_err.message]);
  end
end
clear jl_can_plot jl_err j u;
