function load = load_default()
%HARP.LOAD_DEFAULT  The load harp.payload takes for a missing field (C: harp_load_default).
%   LOAD = HARP.LOAD_DEFAULT() is a weight hanging at the distal link's origin: direction
%   [0 0 -1] (world frame, normalised), point [0 0 0] (m, distal link's frame), gravity
%   [0 0 -9.81] (m/s^2), tendon_state 'pulled' ('released', 'worst': docs/model.md §8) and
%   load_cap 1e3 (a joint that holds 1000 times its own wrench is unbounded).
  load = struct('direction', [0, 0, -1], 'point', [0, 0, 0], 'gravity', [0, 0, -9.81], ...
                'tendon_state', 'pulled', 'load_cap', 1e3);
end
