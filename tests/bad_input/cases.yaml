# The bad-input corpus (validation P5), read by tests/pipeline.rs.
#
# One entry per case:
#   name      unique case name (default: the file name without extension)
#   file      the input, relative to this folder; a `make:` case gets a file the test builds
#   make      optional: `truncated-hdf5` (a real particles.h5 cut in half), `missing` (a path
#             that does not exist). (foreign.h5 and other_schema.h5 are committed files, written
#             with h5py: an HDF5 file created by the test process itself could be held locked by
#             a child process of a parallel test that inherited its descriptor.)
#   command   run | check | inspect (`run` always gets `--out <a fresh temp dir>`, and
#             `--threads 1` unless `args` give --threads)
#   args      extra command-line arguments (default none)
#   exit      the expected exit code
#   message   a fragment stderr must contain: the key and what was expected
#   also      more fragments stderr must contain (default none)
#   names_file  whether stderr must name the input file (default true)
#   lines     the most lines stdout + stderr may have together (default 1 for check and inspect,
#             4 for run: its stage lines come before the error)
#   fixed     optional: the library bug the case once exposed (fixed in issue 4; the case is
#             its regression test)
#
# For every case the test also checks: stderr is exactly one line, starts with `error: `, has no
# "panicked", no backtrace and no libhdf5 error stack.

# --- malformed YAML and the top level
- file: yaml_bad_indent.yaml
  command: check
  exit: 2
  message: "(yaml): not valid YAML: mapping values are not allowed"
- file: yaml_tab.yaml
  command: check
  exit: 2
  message: "(yaml): not valid YAML: found a tab character"
- file: yaml_unclosed_bracket.yaml
  command: check
  exit: 2
  message: "(yaml): not valid YAML: did not find expected ',' or ']'"
- file: empty.yaml
  command: check
  exit: 2
  message: "version: missing: expected the scene format version (1)"
- file: top_is_list.yaml
  command: check
  exit: 2
  message: "(top level): expected a map of sections"
- file: missing_version.yaml
  command: check
  exit: 2
  message: "version: missing: expected the scene format version (1)"
- file: version_2.yaml
  command: check
  exit: 2
  message: "version: this build reads scene version 1, the file is version 2"
- name: scene_file_missing
  file: no_such_scene.yaml
  make: missing
  command: check
  exit: 2
  message: "cannot read the scene file"

# --- unknown keys at every level
- file: unknown_key_top.yaml
  command: check
  exit: 2
  message: "solvers: unknown field `solvers`, expected one of `version`"
- file: unknown_key_geometry.yaml
  command: check
  exit: 2
  message: "geometry.color: unknown field `color`, expected one of `rectangle`"
- file: unknown_key_rectangle.yaml
  command: check
  exit: 2
  message: "geometry.rectangle.center: unknown field `center`, expected `min` or `max`"
- file: unknown_key_particles.yaml
  command: check
  exit: 2
  message: "particles.latice: unknown field `latice`, expected one of `spacing`, `lattice`"
  also: ["did you mean `particles.lattice`?"]
- file: unknown_key_kernel.yaml
  command: check
  exit: 2
  message: "kernel.re: unknown field `re`, expected one of `radius`"
- file: unknown_key_material.yaml
  command: check
  exit: 2
  message: "material.poisson: unknown field `poisson`, expected one of `plane`, `E`, `nu`"
- file: unknown_key_creep.yaml
  command: check
  exit: 2
  message: "material.creep.alpah: unknown field `alpah`, expected one of `law`, `alpha`"
  also: ["did you mean `material.creep.alpha`?"]
- file: unknown_key_boundary.yaml
  command: check
  exit: 2
  message: "boundary[0].color: unknown field `color`, expected one of `name`, `edge`"
- file: unknown_key_loading.yaml
  command: check
  exit: 2
  message: "loading[0].step: unknown field `step`, expected one of `load`, `hold`, `unload`, `cycles`"
- file: unknown_key_hold.yaml
  command: check
  exit: 2
  message: "loading[1].hold.time: unknown field `time`, expected `duration` or `control`"
- file: unknown_key_time.yaml
  command: check
  exit: 2
  message: "time.dt: unknown field `dt`, expected one of `integrator`"
- file: unknown_key_solver.yaml
  command: check
  exit: 2
  message: "solver.method: unknown field `method`, expected one of `linear`"
- file: unknown_key_output.yaml
  command: check
  exit: 2
  message: "output.format: unknown field `format`, expected one of `dir`, `fields`, `times`"
- file: unknown_key_history.yaml
  command: check
  exit: 2
  message: "output.history.probe: unknown field `probe`, expected `region` or `axis`"

# --- wrong types
- file: type_E_string.yaml
  command: check
  exit: 2
  message: "material.E: invalid type: string \"stiff\", expected a number"
- file: type_spacing_list.yaml
  command: check
  exit: 2
  message: "particles.spacing: invalid type: sequence, expected a number"
- file: type_nu_map.yaml
  command: check
  exit: 2
  message: "material.nu: invalid type: map, expected a number"

# --- out-of-range values
- file: E_zero.yaml
  command: check
  exit: 2
  message: "material.E: expected a number > 0 (MPa), got 0"
- file: E_negative.yaml
  command: check
  exit: 2
  message: "material.E: expected a number > 0 (MPa), got -144199"
- file: nu_half.yaml
  command: check
  exit: 2
  message: "material.nu: expected a number in (-1, 0.5), got 0.5"
- file: nu_minus_one.yaml
  command: check
  exit: 2
  message: "material.nu: expected a number in (-1, 0.5), got -1"
- file: spacing_zero.yaml
  command: check
  exit: 2
  message: "particles.spacing: expected a number > 0 (m), got 0"
- file: spacing_negative.yaml
  command: check
  exit: 2
  message: "particles.spacing: expected a number > 0 (m), got -0.001"
- file: spacing_too_large.yaml
  command: check
  exit: 2
  message: "particles.spacing: expected a spacing of at most half the body's smaller extent (0.025000 m), got 0.03"
- file: jitter_half.yaml
  command: check
  exit: 2
  message: "particles.jitter: expected a number in [0, 0.45) (fraction of the spacing), got 0.5"
- file: boundary_layers_5.yaml
  command: check
  exit: 2
  message: "particles.boundary_layers: expected a whole number from 0 to 4 (layers), got 5"
- file: too_many_conditions.yaml
  command: check
  exit: 2
  message: "boundary[32].name: at most 32 boundary conditions and particle groups together (a 32-bit mask), got 33 (33 boundary conditions, 0 groups)"
- file: consistent_on_layers.yaml
  command: check
  exit: 2
  message: "particles.boundary_layers: 1 with kernel.scheme `consistent`: the collocation schemes are consistent on lattices only"
  also: ["use the default kernel.scheme `lifted` (elastic and creep)"]
- file: boundary_layers_fraction.yaml
  command: check
  exit: 2
  message: "particles.boundary_layers: expected a whole number from 0 to 4 (layers), got 1.5"
- file: kernel_radius_1.yaml
  command: check
  exit: 2
  message: "kernel.radius: expected a number in (1, 6] (units of the spacing), got 1"
- file: kernel_radius_7.yaml
  command: check
  exit: 2
  message: "kernel.radius: expected a number in (1, 6] (units of the spacing), got 7"
- file: thickness_negative.yaml
  command: check
  exit: 2
  message: "material.thickness: expected a number > 0 (m), got -1"
- file: temperature_minus_300.yaml
  command: check
  exit: 2
  message: "material.temperature: expected a number in (-273.15, 2000] (°C), got -300"
- file: unknown_scheme.yaml
  command: check
  exit: 2
  message: "kernel.scheme: expected `lifted`, `lsmps`, `variational`, `consistent` or `paper`, got \"sph\""
- file: unknown_lattice.yaml
  command: check
  exit: 2
  message: "particles.lattice: expected `square` or `hex`, got \"triangle\""
- file: solver_lu_unknown.yaml
  command: check
  exit: 2
  message: "solver.lu: expected `faer` or `umfpack`, got \"umfpac\""
  also: ["did you mean `umfpack`?"]
- file: solver_preconditioner_unknown.yaml
  command: check
  exit: 2
  message: "solver.preconditioner: expected `amg` or `ilu0`, got \"multigrid\""
- name: set_solver_preconditioner_unknown
  file: base_valid.yaml
  command: run
  args: ["--set", "solver.linear=iterative", "--set", "solver.preconditioner=jacobi"]
  exit: 2
  message: "solver.preconditioner: expected `amg` or `ilu0`, got \"jacobi\""
  also: ["(the value came from `--set solver.preconditioner=jacobi`)"]

# --- geometry and boundary
- file: geometry_two_shapes.yaml
  command: check
  exit: 2
  message: "geometry: expected exactly one of rectangle, circle, polygon, union, difference; got rectangle, circle"
- file: geometry_hole_covers_body.yaml
  command: check
  exit: 2
  # A model error, raised by `generate`: it names neither the file nor `geometry`, and blames
  # the spacing (see the report); the case pins the exit code and that it does not panic.
  message: "no lattice point lies inside the geometry"
  names_file: false
- file: edge_not_on_boundary.yaml
  command: check
  exit: 2
  message: "boundary[2].edge: this edge is not on the boundary of the geometry"
- file: boundary_duplicate_name.yaml
  command: check
  exit: 2
  message: "boundary[1].name: the name \"left\" is used twice"
- file: boundary_two_kinds.yaml
  command: check
  exit: 2
  message: "boundary[2]: expected exactly one of `clamp: true`, `symmetry: true`, `displacement: [ux, uy]`, `traction: ...`; got clamp, traction"
- file: symmetry_on_circle.yaml
  command: check
  exit: 2
  message: "boundary[0].symmetry: a symmetry plane needs a straight edge"
- file: parabolic_on_arc.yaml
  command: check
  exit: 2
  message: "boundary[0].traction.parabolic: a parabolic traction needs a straight edge"

# --- a body without support: a model error of the preload stage (only `run` finds it)
- file: no_support.yaml
  command: run
  exit: 2
  message: "the body has no support against a rigid translation"
  also: ["add a clamp or displacement condition"]
  names_file: false
- file: one_symmetry_plane.yaml
  command: run
  exit: 2
  message: "the body has no support against a rigid translation along (1.000, 0.000)"
  names_file: false

# --- creep
- file: creep_unknown_law.yaml
  command: check
  exit: 2
  message: "material.creep.law: expected one of `ornl-304h`, `blackburn`, `norton`, `norton-bailey`, got \"garofalo\""
- file: norton_missing_n.yaml
  command: check
  exit: 2
  message: "material.creep.n: missing: expected a number > 0 (stress exponent)"
- file: norton_negative_A.yaml
  command: check
  exit: 2
  message: "material.creep.A: expected a number > 0 (1/h per MPa^n, strain as a fraction), got -1"
- file: ornl_300C.yaml
  command: check
  exit: 2
  message: "material.creep: law `ornl-304h` needs material.temperature in the ORNL bands"
  also: ["got 300 °C"]
- file: ornl_900C.yaml
  command: check
  exit: 2
  message: "material.creep: law `ornl-304h` needs material.temperature in the ORNL bands"
  also: ["got 900 °C"]
- file: norton_bailey_units.yaml
  command: check
  exit: 2
  message: "material.creep.hardening: `units` is not available with law `norton-bailey`"
- file: creep_without_temperature.yaml
  command: check
  exit: 2
  message: "material.temperature: missing: a creep law needs the temperature (°C)"
- file: schedule_no_step_load.yaml
  command: check
  exit: 2
  message: "loading[0]: the schedule must start with a step load"
- file: schedule_ramped_first_load.yaml
  command: check
  exit: 2
  message: "loading[0]: the schedule must start with a step load"
- file: hold_control_banana.yaml
  command: check
  exit: 2
  message: "loading[1].hold.control: expected `load` or `displacement`, got \"banana\""
- file: displacement_hold_no_traction.yaml
  command: check
  exit: 2
  message: "loading: a hold with `control: displacement` needs a traction condition"
- file: output_time_after_end.yaml
  command: check
  exit: 2
  message: "output.times: the last output time 20 h is after the end of the load schedule (10 h)"
- file: output_times_decreasing.yaml
  command: check
  exit: 2
  message: "output.times[1]: expected increasing times (h), got 1 after 10"

# --- the command line
- name: set_misspelt_key
  file: base_valid.yaml
  command: check
  args: ["--set", "particles.spaceing=1"]
  exit: 2
  message: "<--set>: particles.spaceing: unknown field `spaceing`"
  also: ["did you mean `particles.spacing`?", "the key came from `--set particles.spaceing=1`"]
- name: set_key_in_wrong_section
  file: base_valid.yaml
  command: check
  args: ["--set", "particle.spacing=0.005"]
  exit: 2
  message: "<--set>: particle: unknown field `particle`"
  also: ["did you mean `particles.spacing`?", "the key came from `--set particle.spacing=0.005`"]
- name: set_misspelt_creep_key
  file: base_valid.yaml
  command: run
  args: ["--set", "material.creep.alpah=2"]
  exit: 2
  message: "<--set>: material.creep.alpah: unknown field `alpah`"
  also: ["did you mean `material.creep.alpha`?", "the key came from `--set material.creep.alpah=2`"]
- name: set_without_equals
  file: base_valid.yaml
  command: check
  args: ["--set", "particles.spacing"]
  exit: 2
  message: "<--set>: particles.spacing: expected key.path=value"
  names_file: false
- name: set_index_out_of_range
  file: base_valid.yaml
  command: check
  args: ["--set", "loading.5.hold.duration=10"]
  exit: 2
  message: "<--set>: loading.5.hold.duration: index 5 is out of range (the list has 2 entries)"
  names_file: false
- name: set_bracket_index_out_of_range
  file: base_valid.yaml
  command: run
  args: ["--set", "boundary[7].traction=[0, 1]"]
  exit: 2
  message: "<--set>: boundary[7].traction: index 7 is out of range (the list has 3 entries)"
  names_file: false
- name: set_value_not_yaml
  file: base_valid.yaml
  command: check
  args: ["--set", "material.E=[1,"]
  exit: 2
  message: "<--set>: material.E: value is not valid YAML"
  names_file: false
- name: set_below_a_value
  file: base_valid.yaml
  command: check
  args: ["--set", "material.E.x=1"]
  exit: 2
  message: "<--set>: material.E.x: 'material.E' is a value, not a section"
  names_file: false
- name: set_bad_value_in_range_check
  file: base_valid.yaml
  command: run
  args: ["--set", "material.nu=0.5"]
  exit: 2
  message: "material.nu: expected a number in (-1, 0.5), got 0.5"
- name: threads_zero
  file: base_valid.yaml
  command: run
  args: ["--threads", "0"]
  exit: 2
  message: "--threads must be at least 1"
  names_file: false
- name: until_unknown_stage
  file: base_valid.yaml
  command: run
  args: ["--until", "banana"]
  exit: 2
  message: "invalid value 'banana' for '--until <STAGE>'"
  names_file: false
  lines: 5   # clap's usage error: the message, the possible values and a hint

# --- inspect
- name: inspect_text_file
  file: not_hdf5.h5
  command: inspect
  exit: 2
  message: "not an HDF5 file (no HDF5 signature); expected a file of schema mpscreep/1"
- name: inspect_empty_file
  file: empty.h5
  command: inspect
  exit: 2
  message: "not an HDF5 file (no HDF5 signature)"
- name: inspect_missing_file
  file: no_such_file.h5
  make: missing
  command: inspect
  exit: 2
  message: "no such file"
- name: inspect_scene_file
  file: base_valid.yaml
  command: inspect
  exit: 2
  message: "not an HDF5 file (no HDF5 signature)"
- name: inspect_truncated_hdf5
  file: truncated.h5
  make: truncated-hdf5
  command: inspect
  exit: 1      # P5: a corrupt checkpoint is a failed read (1), not a usage error
  message: "not a readable HDF5 file (truncated or corrupt?)"

# --- cases that were library bugs (fixed in issue 4; regressions now)
- name: inspect_foreign_hdf5
  file: foreign.h5
  command: inspect
  exit: 2
  message: "not an mpscreep file (no root attribute `schema`; expected mpscreep/1)"
  lines: 12
  fixed: >-
    inspect of an HDF5 file that is not ours prints a warning and the listing and exits 0;
    P5 asks for exit 2 (src/io/hdf5.rs, inspect: meta_of's error is only a warning)
- name: inspect_other_schema_hdf5
  file: other_schema.h5
  command: inspect
  exit: 2
  message: "schema mpscreep/2 is not supported; this build reads mpscreep/1"
  lines: 12
  fixed: >-
    inspect of a file of another schema version exits 0 with a warning (src/io/hdf5.rs, inspect)
- name: anchor_far_away_panics
  file: anchor_huge.yaml
  command: check
  exit: 2
  message: "particles.anchor"
  fixed: >-
    particles.anchor = [1e300, 1e300] passes validation and panics in generate
    (src/stages/generate.rs:138, `floor() as i64 - 1`: attempt to subtract with overflow);
    exit 101 in debug, a misleading "the spacing is too large" in release
- name: check_misses_missing_support
  file: no_support.yaml
  command: check
  exit: 2
  message: "no support"
  names_file: false
  fixed: >-
    `check` says "(valid)" and exits 0 for a body without support, which `run` refuses
    (src/report.rs: check does not call DofMap::check_support)
- name: no_support_names_file_and_key
  file: no_support.yaml
  command: run
  exit: 2
  message: "boundary"
  fixed: >-
    model errors (Error::Model) name neither the scene file nor the key: "error: the body has
    no support against ..." (src/system.rs:192, and every Error::Model)
- name: set_index_into_absent_list
  file: base_elastic_valid.yaml
  command: check
  args: ["--set", "loading.5.hold.duration=10"]
  exit: 2
  message: "out of range"
  names_file: false
  fixed: >-
    --set with a list index into a list the scene does not have creates a map `{"5": ...}`
    and fails later with the unclear "loading: invalid type: map, expected a sequence"
    (src/config/mod.rs, apply_override)
- name: checkpoint_interval_zero
  file: checkpoint_hours_zero.yaml
  command: check
  exit: 2
  message: "output.checkpoint_every.hours: expected a number > 0"
  fixed: >-
    the corpus had a 1e-300 h interval here, which made `run` take forever while the creep march
    cut every step to the next checkpoint time; checkpoints no longer cut steps (a tiny interval
    now only checkpoints after every step), and the interval must still be > 0
- name: too_many_groups_panics
  file: too_many_groups.yaml
  command: check
  exit: 2
  message: "at most 32 boundary conditions and particle groups together"
  fixed: >-
    3 boundary conditions + 30 particle groups pass validation (the limit of 32 counts only the
    boundary conditions, src/config/boundary.rs; `_particles` is unused) and `generate` panics
    with "attempt to shift left with overflow" (src/stages/generate.rs:315, `1u32 << (n_bc + g)`)
- name: group_name_equals_boundary_name
  file: group_name_equals_boundary_name.yaml
  command: check
  exit: 2
  message: "the name \"left\" is already used by boundary[0].name"
  fixed: >-
    a particle group may take the name of a boundary condition: particles.h5's group_names then
    holds `left` twice and output.history.region `left` is ambiguous (names are checked for
    uniqueness only within boundary and within particles.groups)

# --- issue 15: sizes that overflow (a rectangle of [1e308, 1e308] gave NaN particle counts
# that passed the size check, and then an error blaming boundary[0].edge)
- name: rectangle_1e308_spacing_1e307
  file: base_elastic_valid.yaml
  command: check
  args: ["--set", "geometry.rectangle.max=[1e308, 1e308]", "--set", "particles.spacing=1e307"]
  exit: 2
  message: "geometry.rectangle.max: expected coordinates of at most 1e12 m in magnitude, got [1e308, 1e308]"
- name: rectangle_min_minus_1e308
  file: base_elastic_valid.yaml
  command: check
  args: ["--set", "geometry.rectangle.min=[-1e308, -1e308]"]
  exit: 2
  message: "geometry.rectangle.min: expected coordinates of at most 1e12 m in magnitude"
- name: circle_radius_1e308
  file: base_elastic_valid.yaml
  command: check
  args: ["--set", "geometry={circle: {center: [0, 0], radius: 1e308}}"]
  exit: 2
  message: "geometry.circle.radius: expected the circle within 1e12 m of the origin"
- name: polygon_point_1e300
  file: base_elastic_valid.yaml
  command: check
  args: ["--set", "geometry={polygon: {points: [[0, 0], [1e300, 0], [0, 1e300]]}}"]
  exit: 2
  message: "geometry.polygon.points[1]: expected coordinates of at most 1e12 m in magnitude"
