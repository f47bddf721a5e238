function mexfile = build_harp(outdir)
%BUILD_HARP  Compile harp.payload, the MEX gateway over harp_nlp's C library.
%   BUILD_HARP(OUTDIR) compiles harp_payload_mex.c (beside this file) with the C library
%   harp_payload.c (in the installed harp_nlp package's c/ folder, read in place) into
%   OUTDIR/+harp/payload.<mexext>, with mex in MATLAB and mkoctfile --mex in Octave. OUTDIR
%   defaults to the current folder; the installed package is left untouched. Add this folder
%   (for harp.robot_default, harp.load_default, harp.problem) and OUTDIR (for harp.payload)
%   to the path:
%
%       addpath(TOOLBOX); build_harp(OUTDIR); addpath(OUTDIR);
%       r = harp.payload(zeros(1, 20), zeros(1, 20), [35 35 35]);
%
%   MEXFILE = BUILD_HARP(...) returns the path of the compiled file. See docs/guide/matlab.md.
  if nargin < 1 || isempty(outdir)
    outdir = pwd;
  end
  here = fileparts(mfilename('fullpath'));
  csrc = fullfile(fileparts(here), 'c');            % harp_nlp/c: harp_payload.h and .c
  if ~exist(fullfile(csrc, 'harp_payload.c'), 'file')
    error('harp:build', 'build_harp: the C library is not in %s', csrc);
  end
  target = fullfile(outdir, '+harp');
  if ~exist(target, 'dir')
    [ok, msg] = mkdir(target);
    if ~ok
      error('harp:build', 'build_harp: cannot create %s: %s', target, msg);
    end
  end
  gateway = fullfile(here, 'harp_payload_mex.c');
  library = fullfile(csrc, 'harp_payload.c');
  % the C library's own flags (harp_nlp.c_include(), its CMakeLists.txt): without the last
  % two it runs at half speed; never -ffast-math, which the library refuses
  flags = {'-O3', '-fno-math-errno', '-fno-trapping-math'};
  if exist('OCTAVE_VERSION', 'builtin')
    mexfile = fullfile(target, 'payload.mex');
    [out, status] = mkoctfile('--mex', ['-I' csrc], flags{:}, '-o', mexfile, gateway, library, '-lm');
    if status ~= 0
      error('harp:build', 'build_harp: mkoctfile failed (%d): %s', status, out);
    end
  else
    optim = {};
    if ~ispc                                        % gcc or clang; MSVC keeps mex's own /O2
      optim = {['COPTIMFLAGS=' strjoin(flags, ' ') ' -DNDEBUG']};
    end
    mex(['-I' csrc], optim{:}, '-outdir', target, '-output', 'payload', gateway, library, '-lm');
    mexfile = fullfile(target, ['payload.' mexext]);
  end
  clear('harp.payload');                            % a rebuilt file is loaded again
end
