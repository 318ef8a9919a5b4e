//! A Markdown report as one web page (`out/reproduce/index.html` beside `report.md`): its
//! tables, and the figures and animations it names shown from the same folder. Nothing is
//! fetched from elsewhere: no script, no external style or font.

use pulldown_cmark::{html, Options, Parser};

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1100px;\
margin:2em auto;padding:0 1em;line-height:1.45;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em;display:block;overflow-x:auto}\
th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left}th{background:#f3f3f3}\
img{max-width:100%;height:auto;display:block;margin:0.5em 0;border:1px solid #eee}\
code{background:#f6f6f6;padding:0 0.2em}h2{border-bottom:1px solid #ddd;margin-top:2em}";

/// The page of `markdown` (CommonMark with tables), titled `title`.
pub fn page(title: &str, markdown: &str) -> String {
    let mut body = String::new();
    html::push_html(&mut body, Parser::new_ext(markdown, Options::ENABLE_TABLES));
    let title = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_images_and_links_become_html() {
        let p = page(
            "a <b>",
            "# T\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![f](f.png) [c](c.csv)\n",
        );
        assert!(p.contains("<title>a &lt;b&gt;</title>"));
        assert!(p.contains("<table>") && p.contains("<td>1</td>"));
        assert!(p.contains("<img src=\"f.png\" alt=\"f\""));
        assert!(p.contains("<a href=\"c.csv\">c</a>"));
        assert!(!p.contains("<script"));
    }
}
