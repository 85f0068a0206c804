//! The page's files, embedded in the binary: no build step, nothing read
//! from disk or from the network at run time.

/// `(content type, body)` of the file at `path`, if the page has one.
pub fn file(path: &str) -> Option<(&'static str, &'static str)> {
    Some(match path {
        "/" | "/index.html" => ("text/html; charset=utf-8", include_str!("page/index.html")),
        "/style.css" => ("text/css; charset=utf-8", include_str!("page/style.css")),
        "/app.js" => (
            "text/javascript; charset=utf-8",
            include_str!("page/app.js"),
        ),
        "/plots.js" => (
            "text/javascript; charset=utf-8",
            include_str!("page/plots.js"),
        ),
        "/favicon.ico" => ("image/svg+xml", include_str!("page/favicon.svg")),
        _ => return None,
    })
}
