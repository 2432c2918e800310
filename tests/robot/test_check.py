import json

from bidemosyn.robot.check import CheckReport


def test_a_median_of_no_case_is_null_in_the_json_summary():
    report = CheckReport(ik_success=1.0, ik_ms_median=0.4, validate_ms_median=float("nan"),
                         plan_ms_median=float("nan"), n_ik=10, n_validate=0, n_plan=0, plan_success=0.0)
    summary = report.summary()
    assert summary["validate_ms_median"] is None and summary["plan_ms_median"] is None
    assert summary["ik_ms_median"] == 0.4
    json.dumps(summary, allow_nan=False)  # valid JSON: no NaN
