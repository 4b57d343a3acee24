//! A tiny document model so that the Markdown and the HTML of a report come from one source.

/// One block of a report document.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    Heading(u8, String),
    Para(String),
    Code(String),
    Table {
        header: Vec<String>,
        rows: Vec<Vec<String>>,
    },
    /// An image file (path relative to the document) with its alt text.
    Image {
        src: String,
        alt: String,
    },
}

/// Markdown (GitHub flavour).
pub fn markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                s.push_str(&"#".repeat(*l as usize));
                s.push(' ');
                s.push_str(t);
                s.push_str("\n\n");
            }
            Block::Para(t) => {
                s.push_str(t);
                s.push_str("\n\n");
            }
            Block::Code(t) => {
                s.push_str("```sh\n");
                s.push_str(t);
                s.push_str("\n```\n\n");
            }
            Block::Table { header, rows } => {
                let cell = |c: &str| c.replace('|', "\\|");
                s.push_str(&format!(
                    "| {} |\n",
                    header
                        .iter()
                        .map(|c| cell(c))
                        .collect::<Vec<_>>()
                        .join(" | ")
                ));
                s.push_str(&format!("|{}\n", "---|".repeat(header.len())));
                for r in rows {
                    s.push_str(&format!(
                        "| {} |\n",
                        r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
                    ));
                }
                s.push('\n');
            }
            Block::Image { src, alt } => {
                s.push_str(&format!("![{alt}]({src})\n\n"));
            }
        }
    }
    s
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Inline Markdown the report uses in paragraphs and cells: `code` spans and **bold**.
fn inline(t: &str) -> String {
    let e = esc(t);
    let mut out = String::new();
    let mut code = false;
    let mut bold = false;
    let mut rest = e.as_str();
    while let Some(c) = rest.chars().next() {
        if rest.starts_with("**") && !code {
            out.push_str(if bold { "</b>" } else { "<b>" });
            bold = !bold;
            rest = &rest[2..];
        } else if c == '`' {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = &rest[1..];
        } else {
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    if code {
        out.push_str("</code>");
    }
    if bold {
        out.push_str("</b>");
    }
    out
}

/// A standalone HTML page. A script checks on load that every image decoded and records the
/// result in `<body data-images="ok N">` (or `broken: names`), which the screenshot test
/// reads back from the rendered DOM.
pub fn html(title: &str, blocks: &[Block]) -> String {
    let mut s = String::new();
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    s.push_str(&format!("<title>{}</title>\n", esc(title)));
    s.push_str(
        "<style>body{font-family:sans-serif;max-width:1600px;margin:2em auto;padding:0 1em;\
         line-height:1.4}table{border-collapse:collapse;margin:1em 0;font-size:0.9em}\
         td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}\
         img{max-width:100%;border:1px solid #ddd}code,pre{background:#f4f4f4}</style>\n",
    );
    s.push_str("</head>\n<body data-images=\"pending\">\n");
    for b in blocks {
        match b {
            Block::Heading(l, t) => s.push_str(&format!("<h{l}>{}</h{l}>\n", inline(t))),
            Block::Para(t) => s.push_str(&format!("<p>{}</p>\n", inline(t))),
            Block::Code(t) => s.push_str(&format!("<pre><code>{}</code></pre>\n", esc(t))),
            Block::Table { header, rows } => {
                s.push_str("<table>\n<tr>");
                for h in header {
                    s.push_str(&format!("<th>{}</th>", inline(h)));
                }
                s.push_str("</tr>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        s.push_str(&format!("<td>{}</td>", inline(c)));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</table>\n");
            }
            Block::Image { src, alt } => s.push_str(&format!(
                "<p><img src=\"{}\" alt=\"{}\"></p>\n",
                esc(src),
                esc(alt)
            )),
        }
    }
    s.push_str(
        "<script>\nwindow.addEventListener('load', function () {\n\
         var imgs = Array.prototype.slice.call(document.images);\n\
         var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });\n\
         document.body.setAttribute('data-images', bad.length === 0 ? 'ok ' + imgs.length :\n\
           'broken: ' + bad.map(function (i) { return i.getAttribute('src'); }).join(' '));\n\
         });\n</script>\n</body>\n</html>\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_html_carry_the_same_content() {
        let b = vec![
            Block::Heading(2, "A <b>".into()),
            Block::Para("x `code` and **bold**".into()),
            Block::Table {
                header: vec!["a".into(), "b|c".into()],
                rows: vec![vec!["1".into(), "2".into()]],
            },
            Block::Image {
                src: "p.png".into(),
                alt: "plot".into(),
            },
        ];
        let m = markdown(&b);
        assert!(m.contains("## A <b>"));
        assert!(m.contains("| a | b\\|c |"));
        assert!(m.contains("![plot](p.png)"));
        let h = html("t", &b);
        assert!(h.contains("<h2>A &lt;b&gt;</h2>"));
        assert!(h.contains("<code>code</code>") && h.contains("<b>bold</b>"));
        assert!(h.contains("<img src=\"p.png\" alt=\"plot\">"));
    }
}
