"""Bad operating-point inputs (curves, stops, load cases): one error line with file, line and field, exit 2.

The same fixtures also run through ``frf --csv`` in tests/test_bad_fixtures_no_output.py (no output).
"""

from __future__ import annotations

from _bad_fixtures import fixture_tests

OPPOINT_BAD = [
    ("oppoint_curve_not_origin.yaml", "oppoint_curve_not_origin.yaml", 15, "mounts[0].w.curve.points", r"does not pass through \(0, 0\)"),
    ("oppoint_curve_origin_force.yaml", "oppoint_curve_origin_force.yaml", 15, "mounts[0].w.curve.points[1]", r"force at zero deflection is 20 N"),
    ("oppoint_curve_not_monotonic.yaml", "oppoint_curve_not_monotonic.yaml", 15, "mounts[0].w.curve.points[2]", r"strictly increasing"),
    ("oppoint_curve_one_point.yaml", "oppoint_curve_one_point.yaml", 15, "mounts[0].w.curve.points", r"at least two"),
    ("oppoint_curve_wrong_units.yaml", "oppoint_curve_wrong_units.yaml", 15, "mounts[0].w.curve.points[0]", r"a length is needed"),
    ("oppoint_curve_csv_not_monotonic.yaml", "oppoint_curve_not_monotonic.csv", 5, "deflection", r"strictly increasing"),
    ("oppoint_curve_two_forms.yaml", "oppoint_curve_two_forms.yaml", 15, "mounts[0].w.curve", r"exactly one of"),
    ("oppoint_stop_negative_clearance.yaml", "oppoint_stop_negative_clearance.yaml", 15, "mounts[0].w.curve.stops.negative.clearance", r"must not be negative"),
    ("oppoint_case_wrong_dimension.yaml", "oppoint_case_wrong_dimension.yaml", 10, "load_cases[0].torque[0]", r"a torque is needed"),
    ("oppoint_case_gravity_without_gravity.yaml", "oppoint_case_gravity_without_gravity.yaml", 9, "load_cases[0].gravity", r"no gravity vector"),
    ("oppoint_case_duplicate_name.yaml", "oppoint_case_duplicate_name.yaml", 10, "load_cases[1].name", r"already used"),
    ("oppoint_case_bare_acceleration.yaml", "oppoint_case_bare_acceleration.yaml", 10, "load_cases[0].acceleration[1]", r"m/s\^2"),
]  # fmt: skip

test_oppoint_table_is_complete, test_oppoint_fixture = fixture_tests("oppoint_", OPPOINT_BAD)
