function p = problem(source)
%HARP.PROBLEM  The problem of a harp-nlp --json output, ready for harp.payload.
%   P = HARP.PROBLEM(SOURCE) reads SOURCE, a file holding the output of any
%   `harp-nlp ... --json` command, or that JSON text itself (text starting with '{'), with
%   jsondecode (MATLAB R2016b and later, Octave 7 and later), and returns its `problem` object
%   (or the object itself, where it is a bare problem) as a struct with the fields
%
%     name      the problem's name
%     phi       1 x n joint angles, rad (eq. 4), from the problem's shape
%     theta     1 x n bending directions, rad
%     tensions  1 x K base tendon tensions, N
%     robot     the problem file's robot keys, as harp.payload takes them
%     load      direction and point (the file's load keys), gravity and tendon_state
%     shape     the shape as the file gives it (straight, arc, s_curve, helix or joints_deg)
%
%   so that  r = harp.payload(p.phi, p.theta, p.tensions, p.robot, p.load)  gives the
%   closed form's payload of the problem. Angles are converted as harp_nlp converts them,
%   deg * (pi / 180). Errors: harp:problem (no problem object, or a form not known here).
  if ~ischar(source) || isempty(source)
    error('harp:problem', 'harp.problem: expected a file name or JSON text');
  end
  text = source;
  if source(1) ~= '{'
    fid = fopen(source, 'r');
    if fid < 0
      error('harp:problem', 'harp.problem: %s: cannot open the file', source);
    end
    text = fread(fid, Inf, '*char')';
    fclose(fid);
  end
  data = jsondecode(text);
  if isstruct(data) && isfield(data, 'problem')
    data = data.problem;
  end
  if ~isstruct(data) || ~isfield(data, 'shape') || ~isfield(data, 'tensions')
    error('harp:problem', 'harp.problem: no problem object (with shape and tensions) in the JSON');
  end
  robot = struct();
  if isfield(data, 'robot') && isstruct(data.robot)
    robot = data.robot;
  end
  n = 20;                                          % robot.links' default (docs/model.md §7)
  if isfield(robot, 'links')
    n = robot.links;
  end
  load = struct();
  if isfield(data, 'load') && isstruct(data.load)
    load = data.load;
  end
  if isfield(data, 'gravity')
    load.gravity = data.gravity(:)';
  end
  if isfield(data, 'tendon_state')
    load.tendon_state = data.tendon_state;
  end
  [phi, theta] = shape_angles(data.shape, n);
  name = '';
  if isfield(data, 'name')
    name = data.name;
  end
  p = struct('name', name, 'phi', phi, 'theta', theta, 'tensions', data.tensions(:)', ...
             'robot', rows(robot), 'load', rows(load), 'shape', data.shape);
end

function s = rows(s)
  % every vector field as a row, as MATLAB users write them
  names = fieldnames(s);
  for i = 1:numel(names)
    v = s.(names{i});
    if isnumeric(v) && isvector(v)
      s.(names{i}) = v(:)';
    end
  end
end

function [phi, theta] = shape_angles(shape, n)
  % the joint angles of a problem file's shape (harp_nlp.model.shapes), rad
  rad = pi / 180;                                  % numpy's deg2rad: x * (pi / 180)
  form = fieldnames(shape);
  if numel(form) ~= 1
    error('harp:problem', 'harp.problem: shape: expected exactly one form');
  end
  args = shape.(form{1});
  direction = 0;
  if isstruct(args) && isfield(args, 'direction_deg')
    direction = args.direction_deg;
  end
  switch form{1}
    case 'straight'
      phi = zeros(1, n);
      theta = zeros(1, n);
    case 'arc'
      phi = repmat(args.bend_deg * rad, 1, n);
      theta = repmat(direction * rad, 1, n);
    case 's_curve'
      split = floor(n / 2);
      if isfield(args, 'split')
        split = args.split;
      end
      sign = -ones(1, n);
      sign(1:split) = 1;
      phi = args.bend_deg * rad * sign;
      theta = repmat(direction * rad, 1, n);
    case 'helix'
      phi = repmat(args.bend_deg * rad, 1, n);
      theta = (direction + args.twist_deg * (0:n - 1)) * rad;
    case 'joints_deg'
      a = reshape(args, [], 2) * rad;
      phi = a(:, 1)';
      theta = a(:, 2)';
    otherwise
      error('harp:problem', 'harp.problem: shape.%s: not a shape form', form{1});
  end
end
