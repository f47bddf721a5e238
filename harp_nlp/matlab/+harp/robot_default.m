function robot = robot_default(links, tendons)
%HARP.ROBOT_DEFAULT  The paper's prototype as a struct of the problem file's robot keys.
%   ROBOT = HARP.ROBOT_DEFAULT(LINKS, TENDONS) (defaults 20 and 3) are the values harp.payload
%   takes for a missing field: the C library's harp_robot_default (docs/model.md §7), with
%   TENDONS tendons evenly spaced from -90 deg and no joint limit (max_bend_deg = Inf).
%   Change a field and pass the struct to harp.payload; every field is optional there.
  if nargin < 1, links = 20; end
  if nargin < 2, tendons = 3; end
  L = 8.5e-3;
  robot = struct('links', links, 'link_length', L, 'tendon_radius', 4.95e-3, ...
                 'channel_length', 6.0e-3, 'contact_radius', 6.35e-3, 'ring_radius', 5.0e-3, ...
                 'friction', 0.58, 'link_mass', 1.0e-3, 'com', [-L / 2, 0, 0], ...
                 'tendon_angles_deg', -90 + (0:tendons - 1) * 360 / tendons, ...
                 'max_bend_deg', Inf, 'tendon_friction', 0);
end
