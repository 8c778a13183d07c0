//! The CSV tables of the studies, written and read with the `csv` crate: RFC 4180
//! quoting (a cell holding a comma, a double quote or a line break is put in double
//! quotes, a quote in it doubled), so that a grid value such as `[0.005, 0.0]` or a name
//! with a comma stays one cell and every row has the header's number of cells. A cell
//! without such a character is written as it is, so a table of numbers has the bytes it
//! had before quoting existed.
//!
//! [`Table::read`] is the one reader of what the studies read back: a sweep's
//! `results.csv` and `profiles.csv`, and (through [`CsvTable`](super::CsvTable)) the
//! numeric files of its runs that the report, its figures and its claims use.

use super::SweepError;
use std::path::Path;

/// A CSV table as text: a header of column names and rows of cells (as many as
/// columns).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names, in file order.
    pub columns: Vec<String>,
    /// The rows, in file order.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these columns.
    pub fn new(columns: Vec<String>) -> Table {
        Table {
            columns,
            rows: Vec::new(),
        }
    }

    /// The table as CSV text (`\n` line ends, quoting where a cell needs it).
    pub fn to_csv(&self) -> String {
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        for row in std::iter::once(&self.columns).chain(&self.rows) {
            w.write_record(row).expect("a CSV row writes into memory");
        }
        let bytes = w.into_inner().expect("a CSV table flushes into memory");
        String::from_utf8(bytes).expect("CSV of UTF-8 cells is UTF-8")
    }

    /// Parse CSV text with a header; a row with another number of cells than the
    /// header is an error naming its line.
    pub fn parse(text: &str) -> Result<Table, csv::Error> {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(text.as_bytes());
        let columns = r.headers()?.iter().map(str::to_string).collect();
        let rows = r
            .records()
            .map(|row| row.map(|row| row.iter().map(str::to_string).collect()))
            .collect::<Result<_, _>>()?;
        Ok(Table { columns, rows })
    }

    /// Read and parse the CSV file `path` (errors name it).
    pub fn read(path: &Path) -> Result<Table, SweepError> {
        let text = crate::io::read_to_string(path)?;
        Table::parse(&text).map_err(|e| SweepError::Csv(crate::io::at(path)(e)))
    }

    /// The cells of one column, in row order.
    pub fn column(&self, name: &str) -> Option<Vec<&str>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k].as_str()).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_with_commas_quotes_and_line_breaks_round_trip_as_one_cell() {
        let mut t = Table::new(vec![
            "silo.orifice_offset".into(),
            "name".into(),
            "q".into(),
        ]);
        t.rows.push(vec![
            "[0.005, 0.0]".into(),
            "a \"b\"\nc".into(),
            "0.1".into(),
        ]);
        t.rows
            .push(vec!["[0.0, 0.0]".into(), "plain".into(), String::new()]);
        let text = t.to_csv();
        assert_eq!(
            text,
            "silo.orifice_offset,name,q\n\"[0.005, 0.0]\",\"a \"\"b\"\"\nc\",0.1\n\"[0.0, 0.0]\",plain,\n"
        );
        assert_eq!(Table::parse(&text).unwrap(), t);
        assert_eq!(t.column("name").unwrap(), ["a \"b\"\nc", "plain"], "{text}");
        assert!(t.column("nothing").is_none());
    }

    #[test]
    fn a_row_of_another_width_is_an_error_naming_its_line() {
        // What the table of a grid over an array looked like before quoting.
        let text = "a,run,q\n0.3,[0.0, 0.0],x=[0.0, 0.0],0.1\n";
        let e = Table::parse(text).unwrap_err().to_string();
        assert!(e.contains("line: 2"), "{e}");
        // A table of numbers reads (an empty line in it is skipped).
        let t = Table::parse("a,b\n1,2\n\n3,\n").unwrap();
        assert_eq!(t.rows, [["1", "2"], ["3", ""]]);
    }
}
