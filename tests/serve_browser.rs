//! `metro serve`'s page in a real browser: headless Chromium loads the page
//! with f1 and slide 27's mix in its address (the page fills its form from
//! it and runs), the test waits for the run to end, and the L1 error the
//! page shows must be the API's for the same settings, to the bit. Then a
//! bad target typed into the field must bring the parser's message beside
//! it. Skipped, with a message, where no browser is installed (CI installs
//! Debian's `chromium` where it can).
//!
//! A second page compares mutate1 with slide 27's mix over repeats: it
//! must show the API's verdict.
//!
//! `METRO_SCREENSHOTS=DIR` also saves both pages after their runs, as
//! DIR/serve.png and DIR/serve-compare.png (the README's pictures).

mod serve_support;

use std::time::{Duration, Instant};

use serde_json::{Value, json};
use serve_support::{Browser, Server, find_browser};

const WIDTH: u32 = 1400;
const HEIGHT: u32 = 1320;
const COMPARE_HEIGHT: u32 = 1720;

/// The browser, or None (the test skipped, with the reason) when it
/// cannot run on this machine.
fn launch(exe: &std::path::Path, width: u32, height: u32) -> Option<Browser> {
    match Browser::launch(exe, width, height) {
        Ok(b) => Some(b),
        Err(e) => {
            eprintln!(
                "skipped: the browser {} does not run here: {e}",
                exe.display()
            );
            None
        }
    }
}

/// How the page writes an L1 error: 5 significant digits (`Plots.num`).
fn shown(x: f64) -> String {
    let digits = (4 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

#[test]
fn the_page_runs_f1_with_the_mix_and_shows_the_apis_l1() {
    let Some(exe) = find_browser() else {
        eprintln!(
            "skipped: no browser (chromium, chromium-browser, google-chrome or $METRO_BROWSER)"
        );
        return;
    };
    let server = Server::start();
    let settings = json!({
        "target": "(x-0.5)^2", "domain": "0,1", "mutations": ["uniform@0.1", "walk:0.1@0.9"],
        "steps": 250_000, "chains": 4, "seed": 2003, "bins": 100,
    });
    let (status, lines) = server.lines("/api/run", &json!({ "settings": settings }));
    assert_eq!(status, 200);
    let api = &lines.last().unwrap()["result"];
    let api_l1 = api["l1_error"].as_f64().unwrap();

    let url = server.url(
        "/?target=(x-0.5)%5E2&domain=0,1&m=uniform@0.1&m=walk:0.1@0.9\
         &steps=250000&chains=4&seed=2003&bins=100&repeat=1&run=1",
    );
    let Some(mut b) = launch(&exe, WIDTH, HEIGHT) else {
        return;
    };
    b.open(&url, WIDTH, HEIGHT);
    let done = b.wait_for(
        "document.querySelector('#status')?.dataset.state === 'done'",
        Duration::from_secs(90),
    );
    assert!(
        done,
        "the page's run did not finish: status {:?}, error {:?}",
        b.eval("document.querySelector('#status')?.textContent"),
        b.eval("document.querySelector('#error')?.textContent")
    );
    let mut l1 = |what: &str| {
        b.eval(&format!(
            "document.querySelector('#view-a dd[data-key=l1]').{what}"
        ))
    };
    let (text, exact) = (l1("textContent"), l1("dataset.value"));
    let exact: f64 = exact.as_str().unwrap().parse().unwrap();
    assert_eq!(exact, api_l1, "the page's L1 error is not the API's");
    assert_eq!(text, Value::from(shown(api_l1)));
    // The histogram is drawn: its canvas holds the bars' blue.
    let blue = b.eval(
        "(() => { const c = document.querySelector('#view-a canvas.hist');
                  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
                  let n = 0; for (let i = 0; i < d.length; i += 4) if (d[i + 2] > d[i] + 60) n++;
                  return n; })()",
    );
    assert!(blue.as_u64().unwrap() > 2000, "{blue} blue pixels");
    // The first histogram came within a second of the run's start.
    let first = b.eval("state.sides.a.firstAt").as_f64().unwrap();
    eprintln!("the page's first histogram {first:.0} ms after pressing run");
    assert!(first < 1000.0, "first histogram after {first} ms");
    // The command line shown is the API's.
    let command = b.eval("document.querySelector('#command').value");
    assert_eq!(command, lines[0]["command"]);
    if let Some(dir) = std::env::var_os("METRO_SCREENSHOTS") {
        b.screenshot(&std::path::Path::new(&dir).join("serve.png"));
    }

    // A bad target typed into the field: the parser's message, inline.
    b.eval(
        "(() => { const t = document.querySelector('#target'); t.value = 'x +* 2';
                  t.dispatchEvent(new Event('input', { bubbles: true })); })()",
    );
    let expected = "--target \"x +* 2\": unexpected '*' at column 4";
    let inline = b.wait_for(
        &format!(
            "document.querySelector('#target-error').textContent === {}",
            Value::from(expected)
        ),
        Duration::from_secs(10),
    );
    assert!(
        inline,
        "the field shows {:?}",
        b.eval("document.querySelector('#target-error').textContent")
    );

    // A long run, then the page goes away: its run stops.
    b.eval(
        "(() => { document.querySelector('#target').value = '(x-0.5)^2';
                  document.querySelector('#steps').value = '100000000';
                  document.querySelector('#run').click(); })()",
    );
    assert!(b.wait_for(
        "document.querySelector('#status').dataset.state === 'running' \
         && state.sides.a.progress !== null",
        Duration::from_secs(10)
    ));
    assert_eq!(server.runs(), 1);
    b.call("Page.navigate", json!({ "url": "about:blank" }));
    let t = Instant::now();
    while server.runs() > 0 {
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "the run of a closed page still goes"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!(
        "the run stopped {:.0} ms after its page closed",
        t.elapsed().as_secs_f64() * 1e3
    );
}

/// Compare mode, slide 28's question: slide 27's 10%/90% mix (A) against
/// mutate2 alone (B) on f1, over 8 repeats on the same seeds; the page shows
/// the API's verdict (A lower, B flagged as stuck) and each side's L1 error.
#[test]
fn the_compare_page_shows_the_apis_verdict() {
    let Some(exe) = find_browser() else {
        eprintln!(
            "skipped: no browser (chromium, chromium-browser, google-chrome or $METRO_BROWSER)"
        );
        return;
    };
    let server = Server::start();
    let side = |m: &[&str]| {
        json!({ "target": "(x-0.5)^2", "domain": "0,1", "mutations": m, "steps": 25_000,
                "chains": 4, "seed": 2003, "bins": 100, "repeat": 8 })
    };
    let (status, lines) = server.lines(
        "/api/compare",
        &json!({ "a": side(&["uniform@0.1", "walk:0.1@0.9"]), "b": side(&["walk:0.1"]) }),
    );
    assert_eq!(status, 200);
    let verdict = &lines.last().unwrap()["verdict"];
    assert_eq!(verdict["lower"], "a", "{verdict}");
    let url = server.url(
        "/?mode=compare&target=(x-0.5)%5E2&domain=0,1&m=uniform@0.1&m=walk:0.1@0.9&mb=walk:0.1\
         &steps=25000&chains=4&seed=2003&bins=100&repeat=8&run=1",
    );
    // Taller: the compare page holds two columns and the repeats' plot.
    let Some(mut b) = launch(&exe, WIDTH, COMPARE_HEIGHT) else {
        return;
    };
    b.open(&url, WIDTH, COMPARE_HEIGHT);
    let done = b.wait_for(
        "document.querySelector('#status')?.dataset.state === 'done'",
        Duration::from_secs(90),
    );
    assert!(
        done,
        "the compare run did not finish: {:?}",
        b.eval("document.querySelector('#status')?.textContent")
    );
    assert_eq!(
        b.eval("document.querySelector('#verdict').textContent"),
        verdict["text"]
    );
    for s in ["a", "b"] {
        let result = &lines
            .iter()
            .find(|l| l["type"] == "done" && l["side"] == s)
            .unwrap()["result"];
        let exact = b.eval(&format!(
            "document.querySelector('#view-{s} dd[data-key=l1]').dataset.value"
        ));
        let exact: f64 = exact.as_str().unwrap().parse().unwrap();
        assert_eq!(exact, result["l1_error"].as_f64().unwrap(), "side {s}");
    }
    if let Some(dir) = std::env::var_os("METRO_SCREENSHOTS") {
        b.screenshot(&std::path::Path::new(&dir).join("serve-compare.png"));
    }
}
