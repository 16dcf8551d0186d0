//! Parsing height maps from CSV and JSON text and files.

use std::path::PathBuf;

use roughness::{
    Format, HeightMap, RoughnessError, detect_format, parse_csv, parse_height_map, parse_json,
    read_height_map, to_csv,
};

fn expected_3x4() -> HeightMap {
    HeightMap::from_nested(&[
        vec![0.0, 1.0, 2.0, 1.5],
        vec![0.5, 1.5, 2.5, 2.0],
        vec![1.0, 2.0, 3.0, 2.5],
    ])
    .unwrap()
}

fn csv_line(err: RoughnessError) -> usize {
    match err {
        RoughnessError::Csv { line, .. } => line,
        other => panic!("expected a CSV error, got {other:?}"),
    }
}

fn temp_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("roughness-io-{name}"))
}

#[test]
fn csv_one_line_per_x_with_comments_blanks_and_whitespace() {
    let text = "# x = 0, 1, 2; y = 0..3 along a line\n\
                \n\
                0.0, 1.0, 2.0, 1.5\n\
                \t 0.5,1.5 ,  2.5,2e0   # trailing comment\n\
                   \n\
                # another comment\n\
                1, +2.0, 3.0, 2.5";
    let map = parse_csv(text).unwrap();
    assert_eq!(map, expected_3x4());
    assert_eq!(map.get(1, 3), 2.0); // line x = 1, field y = 3
    assert_eq!(parse_height_map(text).unwrap(), map);
}

#[test]
fn csv_accepts_crlf_bom_and_single_column() {
    let map = parse_csv("\u{feff}1.0,2.0\r\n3.0,4.0\r\n").unwrap();
    assert_eq!(map.to_nested(), vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    let column = parse_csv("1\n2\n3\n").unwrap();
    assert_eq!((column.lx(), column.ly()), (3, 1));
}

#[test]
fn csv_ragged_rows_report_the_line() {
    let err = parse_csv("# header\n1,2,3\n\n4,5\n").unwrap_err();
    assert!(err.to_string().contains("ragged"), "{err}");
    assert_eq!(csv_line(err), 4);
    assert_eq!(csv_line(parse_csv("1,2\n3,4,5\n").unwrap_err()), 2);
}

#[test]
fn csv_non_numeric_and_empty_fields_are_errors() {
    let err = parse_csv("1,2\n3,abc\n").unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("abc") && msg.contains("field 2") && msg.contains("line 2"),
        "{msg}"
    );
    assert_eq!(csv_line(parse_csv("1,,2\n").unwrap_err()), 1);
    assert_eq!(csv_line(parse_csv("1,2,\n").unwrap_err()), 1);
    assert_eq!(csv_line(parse_csv("1 2\n").unwrap_err()), 1);
}

#[test]
fn csv_non_finite_values_are_errors() {
    for bad in ["NaN", "nan", "inf", "-infinity", "1e999"] {
        let err = parse_csv(&format!("0,0\n0,{bad}\n")).unwrap_err();
        assert!(err.to_string().contains("finite"), "{bad}: {err}");
        assert_eq!(csv_line(err), 2);
    }
}

#[test]
fn empty_input_is_an_error() {
    for text in ["", "   \n\n", "# only a comment\n  # and another\n"] {
        assert_eq!(parse_csv(text), Err(RoughnessError::NoData), "{text:?}");
        assert_eq!(
            parse_height_map(text),
            Err(RoughnessError::NoData),
            "{text:?}"
        );
    }
    assert_eq!(parse_json("[]"), Err(RoughnessError::NoData));
    assert_eq!(
        parse_json(r#"{"heights": []}"#),
        Err(RoughnessError::NoData)
    );
    assert!(matches!(
        parse_json("[[]]"),
        Err(RoughnessError::EmptyMap { lx: 1, ly: 0 })
    ));
}

#[test]
fn json_bare_nested_array() {
    let text = " \n [[0.0, 1.0, 2.0, 1.5], [0.5, 1.5, 2.5, 2.0], [1, 2, 3, 2.5]]";
    assert_eq!(detect_format(text), Format::Json);
    assert_eq!(parse_json(text).unwrap(), expected_3x4());
    assert_eq!(parse_height_map(text).unwrap(), expected_3x4());
}

#[test]
fn json_object_with_heights_field_like_a_summary() {
    let text = r#"{
        "l": 3,
        "seed": 17,
        "roughness": {"w_x": 0.1, "w_y": 0.2, "w": 0.15},
        "heights": [[0.0, 1.0, 2.0, 1.5], [0.5, 1.5, 2.5, 2.0], [1.0, 2.0, 3.0, 2.5]],
        "notes": "other fields are ignored"
    }"#;
    assert_eq!(parse_height_map(text).unwrap(), expected_3x4());
    assert_eq!(
        parse_height_map(&format!("\u{feff}{text}")).unwrap(),
        expected_3x4()
    );
}

#[test]
fn json_errors_are_clear() {
    let json_msg = |text: &str| match parse_json(text) {
        Err(RoughnessError::Json { message }) => message,
        other => panic!("expected a JSON error for {text}, got {other:?}"),
    };
    assert!(json_msg(r#"{"height": [[1]]}"#).contains("`heights`"));
    assert!(json_msg(r#"{"heights": 3}"#).contains("not an array"));
    assert!(json_msg("[[1, 2], 3]").contains("heights[1]"));
    assert!(json_msg("[[1, null]]").contains("heights[0][1]"));
    assert!(json_msg(r#"[[1, "2"]]"#).contains("heights[0][1]"));
    assert!(json_msg("42").contains("expected"));
    // JSON has no NaN; serde_json rejects it as invalid syntax.
    let _ = json_msg("[[1, NaN]]");
    let _ = json_msg("[[1, 2]");
    assert_eq!(
        parse_json("[[1, 2], [3]]"),
        Err(RoughnessError::Ragged {
            x: 1,
            expected: 2,
            got: 1
        })
    );
}

#[test]
fn format_detection() {
    assert_eq!(detect_format("[[1]]"), Format::Json);
    assert_eq!(detect_format("  {\"heights\": [[1]]}"), Format::Json);
    assert_eq!(detect_format("1,2\n"), Format::Csv);
    assert_eq!(detect_format("# comment\n[1]"), Format::Csv);
    assert_eq!(detect_format(""), Format::Csv);
}

#[test]
fn csv_and_serde_round_trips_are_exact() {
    let map = HeightMap::from_fn(5, 4, |x, y| {
        (x as f64 + 0.1).powf(1.7) - (y as f64).sqrt() / 3.0
    })
    .unwrap();
    assert_eq!(parse_csv(&to_csv(&map)).unwrap(), map);
    let json = serde_json::to_string(&map).unwrap();
    assert!(json.starts_with(r#"{"heights":[["#), "{json}");
    assert_eq!(parse_json(&json).unwrap(), map);
    assert_eq!(serde_json::from_str::<HeightMap>(&json).unwrap(), map);
    let bad = serde_json::from_str::<HeightMap>(r#"{"heights": [[1, 2], [3]]}"#);
    assert!(bad.unwrap_err().to_string().contains("ragged"));
}

#[test]
fn read_files_of_both_formats() {
    let csv = temp_path("map.csv");
    std::fs::write(&csv, "0,1\n2,3\n").unwrap();
    let json = temp_path("summary.json");
    std::fs::write(&json, r#"{"heights": [[0, 1], [2, 3]]}"#).unwrap();
    let a = read_height_map(&csv).unwrap();
    let b = read_height_map(&json).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.get(1, 0), 2.0);
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let path = temp_path("does-not-exist.csv");
    let err = read_height_map(&path).unwrap_err();
    assert!(
        matches!(&err, RoughnessError::Io { path: p, .. } if *p == path),
        "{err:?}"
    );
    assert!(err.to_string().contains("does-not-exist.csv"), "{err}");
}
