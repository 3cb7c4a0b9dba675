% Octave half of the MAT fixtures (see README.md): reads dataset.csv (written by
% make_fixtures.py) and saves it with Octave's own writer, `save -v7` (zlib-compressed).
here = fileparts(mfilename('fullpath'));
d = dlmread(fullfile(here, 'dataset.csv'), ',', 2, 0);
names = {'time', 'fb1', 'fb2', 'fb3', 'fb4', 'fb5', 'fb6', 'acc1', 'acc2', 'acc3', ...
         'acc4', 'acc5', 'acc6', 'fm1', 'fm2', 'fm3', 'fm4', 'fm5', 'fm6'};
for k = 1:numel(names)
  eval(sprintf('%s = d(:, %d);', names{k}, k));
end
rate_hz = 5000;
save('-v7', fullfile(here, 'octave_vars_v7.mat'), names{:}, 'rate_hz');
% the dSPACE shape, channels in file order
exp = struct();
exp.X.Name = 'Time';
exp.X.Data = d(:, 1)';
for k = 2:numel(names)
  exp.Y(k - 1).Name = ['Model Root/sensors/' names{k}];
  exp.Y(k - 1).Data = d(:, k)';
end
save('-v7', fullfile(here, 'octave_dspace.mat'), 'exp');
printf('%s\n', version());
