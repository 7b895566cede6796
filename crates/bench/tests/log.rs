//! The bench-log reader names what is wrong and where.

use softleg_bench::log::BenchLog;

const HEADER: &str = "time_s,flow_dm3_s,p_gauge_kpa,p_atm_kpa,temp_c,angle_deg,torque_nm,mass_g";

fn parse(body: &str) -> Result<BenchLog, String> {
    BenchLog::parse_csv(body, "lab.csv").map_err(|e| e.to_string())
}

#[test]
fn a_lab_log_with_reordered_and_extra_columns_is_read() {
    let text = "note,mass_g,time_s,flow_dm3_s,p_gauge_kpa,p_atm_kpa,temp_c,angle_deg,torque_nm\n\
                a,1.2,0.00,0.0,1.6,101.3,25.0,60.0,0.0\n\
                b,1.3,0.05,0.5,3.0,101.3,25.1,60.0,1.5\n";
    let log = parse(text).unwrap();
    assert_eq!(log.rows.len(), 2);
    assert_eq!(log.rows[1].mass_g, 1.3);
    assert_eq!(log.rows[1].torque_nm, 1.5);
}

#[test]
fn errors_name_the_line_and_the_column() {
    let good = "0.00,0.0,1.6,101.3,25.0,60.0,0.0,1.2";
    let cases = [
        (
            format!("time_s,flow_dm3_s,p_gauge_kpa,p_atm_kpa,temp_c,angle_deg,mass_g\n{good}\n"),
            "missing column torque_nm",
        ),
        (
            format!("{HEADER}\n{good}\n0.05,abc,1.6,101.3,25.0,60.0,0.0,1.2\n"),
            "line 3, column flow_dm3_s: 'abc' is not a number",
        ),
        (
            format!("{HEADER}\n{good}\n0.05,0.0,NaN,101.3,25.0,60.0,0.0,1.2\n"),
            "line 3, column p_gauge_kpa",
        ),
        (
            format!("{HEADER}\n{good}\n0.00,0.0,1.6,101.3,25.0,60.0,0.0,1.2\n"),
            "line 3, column time_s: 0 does not increase",
        ),
        (
            format!("{HEADER}\n{good}\n0.05,0.0,1.6,101.3,25.0,60.0,0.0,-2\n"),
            "line 3, column mass_g: -2 is outside",
        ),
        (
            format!("{HEADER}\n{good}\n0.05,0.0,1.6,900,25.0,60.0,0.0,1.2\n"),
            "line 3, column p_atm_kpa",
        ),
        (
            format!("{HEADER}\n{good}\n0.05,0.0,1.6,101.3,25.0,60.0,0.0\n"),
            "line 3",
        ),
        (format!("{HEADER}\n"), "no data rows"),
    ];
    for (text, expected) in cases {
        let err = parse(&text).unwrap_err();
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
        assert!(err.starts_with("lab.csv: "), "{err}");
        assert!(!err.contains('\n'), "one line: {err}");
    }
}
