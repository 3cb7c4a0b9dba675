//! The CSV table of a 6x6 frequency response, shared by `frf --csv` and `model --csv`:
//! column `freq_hz` first, then one column per quantity and entry, named `{kind}_r{o}_c{i}`
//! with `o` the output (row) and `i` the input (column), both 1..6, in the order: every kind,
//! then outputs, then inputs. Values in Rust's `{:e}` notation.

/// Render the table. `tables[n] = (kind, t)` with `t[o][i][k]` the entry (output `o`, input
/// `i`) at frequency `freq_hz[k]`.
pub fn frf_csv(freq_hz: &[f64], tables: &[(&str, &[Vec<Vec<f64>>])]) -> String {
    let mut t = String::from("freq_hz");
    for (kind, table) in tables {
        for (o, row) in table.iter().enumerate() {
            for i in 0..row.len() {
                t.push_str(&format!(",{kind}_r{}_c{}", o + 1, i + 1));
            }
        }
    }
    t.push('\n');
    for (k, fk) in freq_hz.iter().enumerate() {
        t.push_str(&format!("{fk:e}"));
        for (_, table) in tables {
            for row in table.iter() {
                for col in row.iter() {
                    t.push_str(&format!(",{:e}", col[k]));
                }
            }
        }
        t.push('\n');
    }
    t
}
