# The bad-input corpus of issue 14: every case file here, its expected `lce check` /
# `lce run` exit status and a fragment of the message (stderr line or stdout).
# run: true -> also run it (tiny settings); other exit-0 cases are too slow to run here.
E_1e400.yaml:
  exit: 2
  fragment: 'lce.E: inf is not a finite number'
E_1e400_with_unit.yaml:
  exit: 2
  fragment: beyond the largest number
E_nan.yaml:
  exit: 2
  fragment: 'lce.E: nan is not a finite number'
E_negative.yaml:
  exit: 2
  fragment: must be > 0
E_overflow_after_conversion.yaml:
  exit: 2
  fragment: beyond the largest number
E_wrong_dimension.yaml:
  exit: 2
  fragment: 'lce.E: ''3 mm'' has units of length, expected a pressure'
T_NI_below_both_temperatures.yaml:
  exit: 2
  fragment: nothing would happen
T_NI_below_reference_cooling.yaml:
  exit: 0
  fragment: 'lce.T_NI: 20 °C is below temperature.reference'
  run: true
T_NI_inf.yaml:
  exit: 2
  fragment: 'lce.T_NI: inf is not a finite number'
T_NI_zero.yaml:
  exit: 2
  fragment: T_NI > 0
additive_stretch_through_zero.yaml:
  exit: 2
  fragment: reaches zero at 61.63 °C
alias_bomb.yaml:
  exit: 2
  fragment: alias bomb
alpha_inf.yaml:
  exit: 2
  fragment: 'lce.alpha: inf is not a finite number'
alpha_zero.yaml:
  exit: 2
  fragment: lce.alpha
below_absolute_zero.yaml:
  exit: 2
  fragment: below absolute zero
beta_nan.yaml:
  exit: 2
  fragment: 'lce.beta: nan is not a finite number'
beta_negative.yaml:
  exit: 2
  fragment: lce.beta
bilayer_element_size_1nm.yaml:
  exit: 2
  fragment: GiB
bilayer_film_thicker_than_plate.yaml:
  exit: 2
  fragment: film.thickness
binary_bytes.yaml:
  exit: 2
  fragment: not a UTF-8 text file
boolean_as_number.yaml:
  exit: 2
  fragment: 'lce.E: True is not a quantity'
cell_wavelengths_huge.yaml:
  exit: 2
  fragment: geometry.cell_wavelengths
clamp_in_bilayer.yaml:
  exit: 2
  fragment: 'clamp: not used by scene ''bilayer'''
comment_only.yaml:
  exit: 2
  fragment: the case file is empty
contact_gap_in_wrinkling.yaml:
  exit: 2
  fragment: not used by scene 'wrinkling'
contact_in_cuboid.yaml:
  exit: 2
  fragment: remove the contact section
control_characters.yaml:
  exit: 2
  fragment: YAML syntax error
convention_typo.yaml:
  exit: 2
  fragment: did you mean 'multiplicative'?
cuboid_tiny_valid.yaml:
  exit: 0
  fragment: ok (scene cuboid
  run: true
deep_nesting.yaml:
  exit: 2
  fragment: nesting too deep
director_four_components.yaml:
  exit: 2
  fragment: give three numbers
director_nan.yaml:
  exit: 2
  fragment: not a finite number
director_strings.yaml:
  exit: 2
  fragment: is not a direction
director_two_components.yaml:
  exit: 2
  fragment: give three numbers
director_yaml11_exponent.yaml:
  exit: 0
  fragment: ok (scene cuboid
  run: true
director_zero.yaml:
  exit: 2
  fragment: has zero length
duplicate_keys.yaml:
  exit: 2
  fragment: duplicate key 'E'
empty.yaml:
  exit: 2
  fragment: the case file is empty
film_in_cuboid.yaml:
  exit: 2
  fragment: 'film: not used by scene ''cuboid'''
film_nu_half.yaml:
  exit: 2
  fragment: film.nu
film_thicker_than_substrate.yaml:
  exit: 2
  fragment: 'substrate.ratio: 0.5: H/h <= 1'
film_thickness_nan.yaml:
  exit: 2
  fragment: 'film.thickness: nan is not a finite number'
final_equals_reference.yaml:
  exit: 2
  fragment: equals temperature.reference
final_in_kelvin_as_number.yaml:
  exit: 0
  fragment: read as °C
gap_inf.yaml:
  exit: 2
  fragment: 'contact.gap: inf is not a finite number'
gap_zero.yaml:
  exit: 2
  fragment: contact.gap
imperfection_inf.yaml:
  exit: 2
  fragment: analysis.imperfection
length_wrong_dimension.yaml:
  exit: 2
  fragment: has units of pressure, expected a length
list_instead_of_mapping.yaml:
  exit: 2
  fragment: must be a mapping
mesh_2d_with_model_3d.yaml:
  exit: 2
  fragment: 'model: ''3d'' needs a tetrahedral or hexahedral mesh, but plate_tri.msh is a 2D'
mesh_bad_boundary_kind.yaml:
  exit: 2
  fragment: 'boundaries.clamp_left: ''clmap'' is not allowed; did you mean ''clamp''? choose clamp,
    {symmetry: x|y|z}, {roller: x|y|z}'
mesh_bad_director_key.yaml:
  exit: 2
  fragment: 'materials.beam.director.form: unknown key for pattern splay_bend; did you mean
    ''from''?'
mesh_bad_director_pattern.yaml:
  exit: 2
  fragment: 'materials.beam.director.pattern: ''twisted'' is not a director pattern'
mesh_cell_data_missing.yaml:
  exit: 2
  fragment: 'materials.all.director.cell_data: no cell data ''directr'' in box_fields.vtu; did
    you mean ''director''?'
mesh_contact_section.yaml:
  exit: 2
  fragment: 'contact.enabled: scene mesh gives its rigid walls as a list'
mesh_file_missing.yaml:
  exit: 2
  fragment: 'geometry.mesh: mesh file not found'
mesh_file_unreadable.yaml:
  exit: 2
  fragment: 'geometry.mesh: cannot read not_a_mesh.msh as a gmsh or ansys mesh'
mesh_geometry_missing.yaml:
  exit: 2
  fragment: 'geometry: required key is missing; give the mesh file'
mesh_interface_as_boundary.yaml:
  exit: 2
  fragment: 'boundaries.interface: ''interface'' of two_layer_tet.msh is an interface inside
    the mesh'
mesh_missing_material.yaml:
  exit: 2
  fragment: 'materials: the volume region ''upper'' of two_layer_tet.msh has no material'
mesh_neo_hookean_with_director.yaml:
  exit: 2
  fragment: 'materials.upper.director: not used by type neo_hookean'
mesh_point_data_in_range.yaml:
  exit: 0
  fragment: 'ok (scene mesh, model 3d)'
mesh_point_data_out_of_range.yaml:
  exit: 2
  fragment: 'temperature.field.point_data: ''T'' ranges from 30 to 80 °C, outside [52.4, 80.5]'
mesh_refinement_1000.yaml:
  exit: 2
  fragment: 'mesh.refinement: 1000: an estimated'
mesh_region_misspelt.yaml:
  exit: 2
  fragment: 'boundaries.clamp_lft: no boundary surface ''clamp_lft'' in valve.msh; did you mean
    ''clamp_left''? its boundary surfaces: bottom, clamp_left, clamp_right, side_minus, side_plus,
    top'
mesh_wall_surface_unknown.yaml:
  exit: 2
  fragment: 'walls[0].surface: no boundary surface ''side'' in valve.msh'
microvalve_cooling_ramp.yaml:
  exit: 0
  fragment: ok (scene microvalve
  note: 'a cooling ramp: runs, no buckling (lead''s analysis stage; slow: check only)'
microvalve_final_60_before_buckling.yaml:
  exit: 0
  fragment: ok (scene microvalve
  note: 'runs and reports no instability once the lead''s analysis stage lands (slow: check only)'
microvalve_width_above_length.yaml:
  exit: 0
  fragment: ok (scene microvalve
  note: 'a plate more than a beam: runs (lead''s analysis stage; slow: check only)'
missing_scene.yaml:
  exit: 2
  fragment: 'scene: required key is missing'
model_not_for_scene.yaml:
  exit: 2
  fragment: is not available for scene 'bilayer'
non_utf8_latin1.yaml:
  exit: 2
  fragment: not a UTF-8 text file
nu_minus_one.yaml:
  exit: 2
  fragment: outside the allowed range
nu_nan.yaml:
  exit: 2
  fragment: lce.nu
nu_too_large.yaml:
  exit: 2
  fragment: outside the allowed range -1 < nu <= 0.5
null_section.yaml:
  exit: 2
  fragment: geometry.size
output_field_unknown.yaml:
  exit: 2
  fragment: output.fields[1]
penalty_tiny.yaml:
  exit: 0
  fragment: ok (scene microvalve
  note: 'runs; the lead''s penetration check turns it into status warning (slow: check only)'
penalty_word.yaml:
  exit: 2
  fragment: choose 'auto' or a stiffness per volume
reference_in_kelvin_as_number.yaml:
  exit: 2
  fragment: for kelvin write
reference_nan.yaml:
  exit: 2
  fragment: 'temperature.reference: nan is not a finite number'
refinement_float.yaml:
  exit: 2
  fragment: mesh.refinement
refinement_huge_integer.yaml:
  exit: 2
  fragment: a value cannot be read
refinement_word.yaml:
  exit: 2
  fragment: mesh.refinement
rtol_nan.yaml:
  exit: 2
  fragment: 'analysis.rtol: nan is not a finite number'
scalar_instead_of_mapping.yaml:
  exit: 2
  fragment: must be a mapping
section_as_scalar.yaml:
  exit: 2
  fragment: 'lce: 5 is not a section'
set_syntax_in_file.yaml:
  exit: 2
  fragment: 'lce.E: unknown key'
size_1e400.yaml:
  exit: 2
  fragment: 'geometry.size: inf is not a finite number'
size_nan.yaml:
  exit: 2
  fragment: 'geometry.size: nan is not a finite number'
size_negative.yaml:
  exit: 2
  fragment: must be > 0
size_subnanometre.yaml:
  exit: 2
  fragment: below 1 nm
size_zero.yaml:
  exit: 2
  fragment: must be > 0
steps_above_max_steps.yaml:
  exit: 2
  fragment: exceed analysis.max_steps (500)
steps_string.yaml:
  exit: 2
  fragment: temperature.steps
steps_zero.yaml:
  exit: 2
  fragment: temperature.steps
study_in_cuboid.yaml:
  exit: 2
  fragment: 'study: unknown key'
substrate_in_bilayer.yaml:
  exit: 2
  fragment: 'substrate: not used by scene ''bilayer'''
tab_indentation.yaml:
  exit: 2
  fragment: YAML syntax error
temperature_wrong_dimension.yaml:
  exit: 2
  fragment: expected a temperature
temperatures_in_kelvin_as_numbers.yaml:
  exit: 2
  fragment: for kelvin write
temperatures_in_kelvin_with_unit.yaml:
  exit: 0
  fragment: ok (scene cuboid
  run: true
unhashable_key.yaml:
  exit: 2
  fragment: a key must be a plain name
unknown_key.yaml:
  exit: 2
  fragment: 'lce.youngs_modulus: unknown key'
unknown_scene.yaml:
  exit: 2
  fragment: did you mean 'cuboid'?
unknown_unit.yaml:
  exit: 2
  fragment: unknown unit 'zorks'
yaml_syntax_error.yaml:
  exit: 2
  fragment: YAML syntax error at line
