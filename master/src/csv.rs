//! The CSV files users give the master (cases, input signals) and the fields it writes: RFC
//! 4180 quoting, a header whose first column is named, rows as long as the header. Messages
//! name the file and the line.

/// Splits one CSV line into fields (RFC 4180 quoting: `"a,b"`, `""` for a quote).
pub fn csv_fields(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return Err(format!("unterminated quote in '{line}'"));
    }
    fields.push(field);
    Ok(fields)
}

/// A CSV field, quoted when it has to be.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A table read from `source` (for messages): its header, whose first column is `first`,
/// and its rows, each with its line number and as many fields as the header. Blank lines
/// are skipped.
pub struct Table {
    pub source: String,
    pub header: Vec<String>,
    pub rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// `what`: what the columns after `first` hold, for the message when the header is missing.
    pub fn parse(text: &str, source: &str, first: &str, what: &str) -> Result<Table, String> {
        let at = |n: usize, e: String| format!("{source}, line {n}: {e}");
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or(format!("{source}: no header line ({first}, then {what})"))?;
        let header = csv_fields(header).map_err(|e| at(1, e))?;
        if header.first().map(|h| h.trim()) != Some(first) {
            return Err(at(1, format!("the first column must be '{first}'")));
        }
        let rows = lines
            .map(|(k, line)| {
                let fields = csv_fields(line).map_err(|e| at(k + 1, e))?;
                if fields.len() != header.len() {
                    let e = format!("{} fields, the header has {}", fields.len(), header.len());
                    return Err(at(k + 1, e));
                }
                Ok((k + 1, fields))
            })
            .collect::<Result<_, String>>()?;
        Ok(Table {
            source: source.to_string(),
            header,
            rows,
        })
    }

    /// A message about line `n` of the table.
    pub fn at(&self, n: usize, e: impl std::fmt::Display) -> String {
        format!("{}, line {n}: {e}", self.source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_round_trip_through_quoting() {
        let f = vec![
            "a".to_string(),
            "b,c".into(),
            "say \"hi\"".into(),
            String::new(),
        ];
        let line: Vec<String> = f.iter().map(|s| csv_field(s)).collect();
        assert_eq!(csv_fields(&line.join(",")).unwrap(), f);
        assert!(csv_fields("\"open").is_err());
    }

    #[test]
    fn a_table_names_the_line_that_is_wrong() {
        let t = Table::parse("case,a.x\n\nk,1\n", "c.csv", "case", "values").unwrap();
        assert_eq!(t.rows, vec![(3, vec!["k".to_string(), "1".into()])]);
        let e = Table::parse("case,a.x\nk,1,2\n", "c.csv", "case", "values")
            .err()
            .unwrap();
        assert_eq!(e, "c.csv, line 2: 3 fields, the header has 2");
        let e = Table::parse("time,u\n", "c.csv", "case", "values")
            .err()
            .unwrap();
        assert_eq!(e, "c.csv, line 1: the first column must be 'case'");
        assert!(Table::parse("\n", "c.csv", "case", "values").is_err());
    }
}
