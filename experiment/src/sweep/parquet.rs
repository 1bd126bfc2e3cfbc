//! A sweep's tables as Parquet (issue 14: "the results as a table, Parquet plus CSV"):
//! `results.parquet` holds the columns of `results.csv`, with the same names in the same
//! order, and `timings.parquet` those of `timings.csv`. The timings are a file of their own,
//! as in CSV, because wall and solve times differ from run to run and `results.parquet`,
//! like `results.csv`, must be the same bytes for the same sweep file on any number of
//! threads.
//!
//! Types: the run index and the random sample are INT64, `success` and `completed` BOOLEAN,
//! the controller and the error message UTF8 strings, every quantity, metric and time DOUBLE.
//! A field that `results.csv` leaves empty is a null here (never NaN): the sample of a sweep
//! without `[random]`, a failed run's metrics, the clearances of a scenario without obstacles,
//! a non-finite number, the error message of a run that did not fail; `completed` is false for
//! a failed run, as in the CSV.
//!
//! What must hold (the tests below, and tests/python/test_sweep_parquet.py with pyarrow): the
//! file reads back to the CSV's header and values, numbers exactly; the same rows give the
//! same bytes (the writer adds no time stamp; its `created_by` names the crate's version).
//! Written uncompressed: one row per run is small, the quantities repeat (dictionary
//! encoding) and the metrics are doubles that a general-purpose codec hardly shrinks.

use std::sync::Arc;

use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;

use crate::error::ExperimentError;
use crate::sweep::execute::RunOutcome;
use crate::sweep::file::Quantity;

/// Rows per row group: a reader can take a large sweep a group at a time.
const ROW_GROUP: usize = 1 << 20;

/// The values of one column (`None`: null).
enum Values {
    /// Never null.
    Index(Vec<i64>),
    Int(Vec<Option<i64>>),
    /// Never null.
    Bool(Vec<bool>),
    Double(Vec<Option<f64>>),
    /// Never null.
    Text(Vec<String>),
    OptionalText(Vec<Option<String>>),
}

struct Column {
    name: String,
    values: Values,
}

impl Column {
    fn new(name: impl Into<String>, values: Values) -> Column {
        Column {
            name: name.into(),
            values,
        }
    }

    /// The column's line of the message type.
    fn schema(&self) -> String {
        let ty = match self.values {
            Values::Index(_) => "required int64",
            Values::Int(_) => "optional int64",
            Values::Bool(_) => "required boolean",
            Values::Double(_) => "optional double",
            Values::Text(_) => "required binary",
            Values::OptionalText(_) => "optional binary",
        };
        let utf8 = match self.values {
            Values::Text(_) | Values::OptionalText(_) => " (UTF8)",
            _ => "",
        };
        format!("  {ty} {}{utf8};\n", self.name)
    }
}

/// A finite number, else null (the CSV's empty field).
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The present values of `values` and the definition levels (1 present, 0 null).
fn split<T: Clone>(values: &[Option<T>]) -> (Vec<T>, Vec<i16>) {
    let present = values.iter().flatten().cloned().collect();
    let levels = values.iter().map(|v| i16::from(v.is_some())).collect();
    (present, levels)
}

fn bytes(text: &str) -> ByteArray {
    ByteArray::from(text.as_bytes().to_vec())
}

/// `columns` (all of the same length) as a Parquet file.
fn write(file: &'static str, columns: &[Column], rows: usize) -> Result<Vec<u8>, ExperimentError> {
    let failed = |e: parquet::errors::ParquetError| ExperimentError::Parquet {
        file,
        message: e.to_string(),
    };
    let message: String = columns.iter().map(Column::schema).collect();
    let schema = parse_message_type(&format!("message sweep {{\n{message}}}\n")).map_err(failed)?;
    let properties = Arc::new(WriterProperties::builder().build());
    let mut writer =
        SerializedFileWriter::new(Vec::new(), Arc::new(schema), properties).map_err(failed)?;
    let mut start = 0;
    while start < rows {
        let end = rows.min(start + ROW_GROUP);
        let mut group = writer.next_row_group().map_err(failed)?;
        for column in columns {
            let Some(mut out) = group.next_column().map_err(failed)? else {
                break;
            };
            match &column.values {
                Values::Index(v) => {
                    out.typed::<Int64Type>()
                        .write_batch(&v[start..end], None, None)
                        .map_err(failed)?;
                }
                Values::Int(v) => {
                    let (present, levels) = split(&v[start..end]);
                    out.typed::<Int64Type>()
                        .write_batch(&present, Some(&levels), None)
                        .map_err(failed)?;
                }
                Values::Bool(v) => {
                    out.typed::<BoolType>()
                        .write_batch(&v[start..end], None, None)
                        .map_err(failed)?;
                }
                Values::Double(v) => {
                    let (present, levels) = split(&v[start..end]);
                    out.typed::<DoubleType>()
                        .write_batch(&present, Some(&levels), None)
                        .map_err(failed)?;
                }
                Values::Text(v) => {
                    let present: Vec<ByteArray> = v[start..end].iter().map(|s| bytes(s)).collect();
                    out.typed::<ByteArrayType>()
                        .write_batch(&present, None, None)
                        .map_err(failed)?;
                }
                Values::OptionalText(v) => {
                    let (present, levels) = split(&v[start..end]);
                    let present: Vec<ByteArray> = present.iter().map(|s| bytes(s)).collect();
                    out.typed::<ByteArrayType>()
                        .write_batch(&present, Some(&levels), None)
                        .map_err(failed)?;
                }
            }
            out.close().map_err(failed)?;
        }
        group.close().map_err(failed)?;
        start = end;
    }
    writer.into_inner().map_err(failed)
}

fn run_index(rows: &[RunOutcome]) -> Column {
    Column::new(
        "run",
        Values::Index(rows.iter().map(|r| r.spec.index as i64).collect()),
    )
}

fn controller(rows: &[RunOutcome]) -> Column {
    Column::new(
        "controller",
        Values::Text(
            rows.iter()
                .map(|r| r.spec.controller.name().to_string())
                .collect(),
        ),
    )
}

/// `results.parquet`: the columns of [`super::table::results_csv`].
pub fn results_parquet(rows: &[RunOutcome]) -> Result<Vec<u8>, ExperimentError> {
    let metric = |name: &str, f: &dyn Fn(&RunOutcome) -> Option<f64>| {
        Column::new(
            name,
            Values::Double(rows.iter().map(|r| f(r).and_then(finite)).collect()),
        )
    };
    let by_body = |r: &RunOutcome, k: usize| {
        r.flown
            .as_ref()
            .ok()
            .and_then(|(m, _)| m.clearance_by_body)
            .map(|c| c[k])
    };
    let mut columns = vec![
        run_index(rows),
        controller(rows),
        Column::new(
            "estimation",
            Values::Text(
                rows.iter()
                    .map(|r| r.spec.estimation.name().to_string())
                    .collect(),
            ),
        ),
        Column::new(
            "sample",
            Values::Int(
                rows.iter()
                    .map(|r| r.spec.sample.map(|k| k as i64))
                    .collect(),
            ),
        ),
    ];
    for q in Quantity::ALL {
        columns.push(metric(q.name(), &|r| Some(r.spec.value(q))));
    }
    columns.push(Column::new(
        "success",
        Values::Bool(rows.iter().map(|r| r.success).collect()),
    ));
    columns.push(Column::new(
        "completed",
        Values::Bool(
            rows.iter()
                .map(|r| r.flown.as_ref().is_ok_and(|(m, _)| m.completed))
                .collect(),
        ),
    ));
    columns.extend([
        metric("goal_distance", &|r| r.flown.as_ref().ok().map(|(_, g)| *g)),
        metric("rms_load_error", &|r| {
            r.flown.as_ref().ok().map(|(m, _)| m.rms_load_error)
        }),
        metric("max_load_error", &|r| {
            r.flown.as_ref().ok().map(|(m, _)| m.max_load_error)
        }),
        metric("rms_estimate_error", &|r| {
            r.flown
                .as_ref()
                .ok()
                .and_then(|(m, _)| m.rms_estimate_error)
        }),
        metric("min_clearance", &|r| {
            r.flown.as_ref().ok().and_then(|(m, _)| m.min_clearance)
        }),
        metric("clearance_quadrotor", &|r| by_body(r, 0)),
        metric("clearance_load", &|r| by_body(r, 1)),
        metric("clearance_link", &|r| by_body(r, 2)),
        metric("slack_time", &|r| {
            r.flown.as_ref().ok().map(|(m, _)| m.slack_time)
        }),
        metric("time_at_limit", &|r| {
            r.flown.as_ref().ok().map(|(m, _)| m.time_at_limit)
        }),
        Column::new(
            "error",
            Values::OptionalText(
                rows.iter()
                    .map(|r| r.flown.as_ref().err().cloned())
                    .collect(),
            ),
        ),
    ]);
    write("results.parquet", &columns, rows.len())
}

/// `timings.parquet`: the columns of [`super::table::timings_csv`].
pub fn timings_parquet(rows: &[RunOutcome]) -> Result<Vec<u8>, ExperimentError> {
    let solve = |f: fn(&crate::metrics::Metrics) -> Option<f64>| {
        Values::Double(
            rows.iter()
                .map(|r| {
                    r.flown
                        .as_ref()
                        .ok()
                        .and_then(|(m, _)| f(m))
                        .and_then(finite)
                })
                .collect(),
        )
    };
    let columns = [
        run_index(rows),
        controller(rows),
        Column::new(
            "wall_seconds",
            Values::Double(rows.iter().map(|r| finite(r.seconds)).collect()),
        ),
        Column::new("qp_solve_median", solve(|m| m.qp_solve_median)),
        Column::new("qp_solve_max", solve(|m| m.qp_solve_max)),
    ];
    write("timings.parquet", &columns, rows.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::Controller;
    use crate::metrics::Metrics;
    use crate::sweep::design::RunSpec;
    use crate::sweep::table::{results_csv, timings_csv};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;

    fn metrics(completed: bool, clearance: Option<[f64; 3]>) -> Metrics {
        Metrics {
            rms_load_error: 0.012_5,
            max_load_error: 0.1 + 0.2,
            rms_estimate_error: Some(0.002_5),
            time_at_limit: 0.0,
            min_clearance: clearance.map(|c| c[0].min(c[1]).min(c[2])),
            min_clearance_time: None,
            min_clearance_body: None,
            min_clearance_obstacle: None,
            clearance_by_body: clearance,
            slack_time: f64::NAN,
            qp_solve_median: Some(1.5e-4),
            qp_solve_max: None,
            completed,
            final_time: 7.0,
        }
    }

    /// An MPC run of a random sample with obstacles, a failed run whose message needs CSV
    /// quoting, and an LQR run without obstacles or sample.
    fn rows() -> Vec<RunOutcome> {
        let spec = |index, controller, sample| RunSpec {
            index,
            controller,
            estimation: Default::default(),
            sample,
            values: [1.1, 0.9, -0.031_25, 1.0 / 3.0, 2.0, 0.25, 1.5],
        };
        vec![
            RunOutcome {
                spec: spec(0, Controller::Mpc, Some(4)),
                flown: Ok((metrics(true, Some([0.25, 0.05, 0.125])), 0.003)),
                success: true,
                seconds: 0.5,
                estimate_error: None,
            },
            RunOutcome {
                spec: spec(1, Controller::Mpc, Some(5)),
                flown: Err("plant: F_max 0.57 is below \"F_min\", refused".into()),
                success: false,
                seconds: 0.01,
                estimate_error: None,
            },
            RunOutcome {
                spec: spec(2, Controller::Lqr, None),
                flown: Ok((metrics(false, None), f64::INFINITY)),
                success: false,
                seconds: 0.25,
                estimate_error: None,
            },
        ]
    }

    fn read(bytes: &[u8]) -> (Vec<String>, Vec<Vec<Field>>) {
        let mut file = tempfile::tempfile().unwrap();
        std::io::Write::write_all(&mut file, bytes).unwrap();
        let reader = SerializedFileReader::new(file).unwrap();
        let names = reader
            .metadata()
            .file_metadata()
            .schema_descr()
            .columns()
            .iter()
            .map(|c| c.name().to_string())
            .collect();
        let rows = reader
            .get_row_iter(None)
            .unwrap()
            .map(|row| {
                row.unwrap()
                    .get_column_iter()
                    .map(|(_, f)| f.clone())
                    .collect()
            })
            .collect();
        (names, rows)
    }

    fn header(csv: &str) -> Vec<String> {
        csv.lines()
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect()
    }

    #[test]
    fn results_parquet_has_the_csv_columns_and_values_with_nulls_for_empty_fields() {
        let rows = rows();
        let (names, table) = read(&results_parquet(&rows).unwrap());
        assert_eq!(names, header(&results_csv(&rows)));
        assert_eq!(table.len(), 3);
        let col = |name: &str| names.iter().position(|n| n == name).unwrap();
        let (ok, failed, lqr) = (&table[0], &table[1], &table[2]);
        assert_eq!(ok[col("run")], Field::Long(0));
        assert_eq!(lqr[col("run")], Field::Long(2));
        assert_eq!(ok[col("controller")], Field::Str("mpc".into()));
        assert_eq!(lqr[col("controller")], Field::Str("lqr".into()));
        assert_eq!(ok[col("sample")], Field::Long(4));
        assert_eq!(lqr[col("sample")], Field::Null);
        assert_eq!(ok[col("start_offset_z")], Field::Double(1.0 / 3.0));
        assert_eq!(failed[col("start_offset_y")], Field::Double(-0.031_25));
        assert_eq!(ok[col("success")], Field::Bool(true));
        assert_eq!(ok[col("completed")], Field::Bool(true));
        assert_eq!(lqr[col("completed")], Field::Bool(false));
        assert_eq!(ok[col("max_load_error")], Field::Double(0.1 + 0.2));
        assert_eq!(ok[col("rms_estimate_error")], Field::Double(0.002_5));
        assert_eq!(ok[col("estimation")], Field::Str("estimate".into()));
        assert_eq!(ok[col("min_clearance")], Field::Double(0.05));
        assert_eq!(ok[col("clearance_link")], Field::Double(0.125));
        assert_eq!(ok[col("error")], Field::Null);
        // The failed run: false, false, its metrics null, its message.
        assert_eq!(failed[col("success")], Field::Bool(false));
        assert_eq!(failed[col("completed")], Field::Bool(false));
        for name in &names[col("goal_distance")..col("error")] {
            assert_eq!(failed[col(name)], Field::Null, "{name}");
        }
        assert_eq!(
            failed[col("error")],
            Field::Str("plant: F_max 0.57 is below \"F_min\", refused".into())
        );
        // No obstacles: no clearances; non-finite numbers (empty in the CSV): null, not NaN.
        for name in [
            "min_clearance",
            "clearance_load",
            "goal_distance",
            "slack_time",
        ] {
            assert_eq!(lqr[col(name)], Field::Null, "{name}");
        }
        assert_eq!(lqr[col("time_at_limit")], Field::Double(0.0));
    }

    #[test]
    fn timings_parquet_has_the_csv_columns() {
        let rows = rows();
        let (names, table) = read(&timings_parquet(&rows).unwrap());
        assert_eq!(names, header(&timings_csv(&rows)));
        assert_eq!(table[0][2], Field::Double(0.5));
        assert_eq!(table[0][3], Field::Double(1.5e-4));
        assert_eq!(table[0][4], Field::Null);
        assert_eq!(table[1][3], Field::Null);
    }

    #[test]
    fn the_same_rows_give_the_same_bytes_and_no_rows_a_readable_file() {
        let rows = rows();
        assert_eq!(
            results_parquet(&rows).unwrap(),
            results_parquet(&rows).unwrap()
        );
        let (names, table) = read(&results_parquet(&[]).unwrap());
        assert_eq!(names, header(&results_csv(&[])));
        assert!(table.is_empty());
    }
}
