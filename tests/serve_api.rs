//! `metro serve`'s API through the binary: the streamed run ends with the
//! JSON that `metro sample` writes for the command line the stream names,
//! bit for bit; bad input is answered with one line (the parser's own
//! message for a bad target) and stops nothing else; a closed page stops
//! its run.

mod serve_support;

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use serve_support::{Answer, Server, without_times};

/// `metro sample`'s JSON for a command line `metro sample …` as the
/// stream's `start` line gives it, run through a shell as a person would.
fn sample_json(command: &str) -> Value {
    let args = command.strip_prefix("metro ").expect("a metro command");
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("\"$0\" {args} --json -"))
        .arg(env!("CARGO_BIN_EXE_metro"))
        .output()
        .expect("sh runs");
    assert!(
        out.status.success(),
        "{command}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("metro sample writes JSON")
}

fn of_type<'a>(lines: &'a [Value], kind: &str, side: &str) -> Vec<&'a Value> {
    lines
        .iter()
        .filter(|l| l["type"] == kind && l["side"] == side)
        .collect()
}

/// Several runs, each streamed in many segments: the `done` line's result
/// is `metro sample --json`'s for the command line of the `start` line
/// (every number exactly, `elapsed_s` aside), and the last progress line
/// shows the final histogram and L1 error.
#[test]
fn a_streamed_run_ends_with_metro_samples_numbers_bit_for_bit() {
    let server = Server::start();
    let bumps = "exp(-(x-0.25)^2/0.0008)+exp(-(x-0.75)^2/0.0008)";
    let cases = [
        json!({ "target": "(x-0.5)^2", "domain": "0,1", "steps": 300_000 }),
        json!({ "target": bumps, "domain": "0,1", "mutations": ["walk:0.05"], "steps": 50_000, "repeat": 3, "seed": 7 }),
        json!({ "target": "exp(-x^2)", "domain": "-1,2", "mutations": ["exp:0.001:0.5@0.3", "gauss:0.2@0.7"],
                "steps": 77_777, "chains": 3, "bins": 37, "start": 0.25, "recording": "visited" }),
    ];
    for settings in cases {
        let (status, lines) = server.lines("/api/run", &json!({ "settings": settings }));
        assert_eq!(status, 200, "{lines:?}");
        let start = of_type(&lines, "start", "a")[0];
        let progress = of_type(&lines, "progress", "a");
        let done = of_type(&lines, "done", "a")[0];
        let result = &done["result"];
        let steps = settings["steps"].as_u64().unwrap();
        // Streamed in segments: several stops per repeat, the last at the end.
        let last = progress.iter().rfind(|p| p["repeat"] == 0).unwrap();
        assert!(progress.len() >= 4, "{} progress lines", progress.len());
        assert_eq!(last["steps"], steps);
        if result["repeats"].is_null() {
            assert_eq!(last["l1_error"], result["l1_error"]);
            assert_eq!(last["density"], result["density"]);
        }
        let cli = sample_json(start["command"].as_str().unwrap());
        assert_eq!(
            without_times(result),
            without_times(&cli),
            "{}",
            start["command"]
        );
        assert_eq!(start["reference_density"], cli["reference_density"]);
    }
}

/// The first histogram reaches the page within a second of pressing run
/// (the issue's measure), here within milliseconds.
#[test]
fn the_first_histogram_comes_within_a_second() {
    let server = Server::start();
    let body =
        json!({ "settings": { "target": "(x-0.5)^2", "domain": "0,1", "steps": 10_000_000 } });
    let t = Instant::now();
    let mut a = Answer::read(server.send("POST", "/api/run", Some(&body.to_string()), ""));
    assert_eq!(a.status, 200);
    let start: Value = serde_json::from_str(&a.line().unwrap()).unwrap();
    assert_eq!(start["type"], "start");
    let first: Value = serde_json::from_str(&a.line().unwrap()).unwrap();
    let took = t.elapsed();
    assert_eq!(first["type"], "progress");
    assert_eq!(first["density"].as_array().unwrap().len(), 100);
    eprintln!("first histogram after {:.1} ms", took.as_secs_f64() * 1e3);
    assert!(
        took < Duration::from_secs(1),
        "first histogram after {took:?}"
    );
}

/// Compare mode: mutate1 against mutate2 alone on f1 (slide 28), over
/// repeats on the same seeds; each side's result is `metro sample
/// --repeat`'s, and the verdict names mutate1 as lower with an interval
/// wholly below 1.
#[test]
fn compare_runs_both_sides_as_metro_sample_and_judges_them() {
    let server = Server::start();
    let side = |m: &str| json!({ "target": "(x-0.5)^2", "domain": "0,1", "mutations": [m], "steps": 20_000, "repeat": 4 });
    let (status, lines) = server.lines(
        "/api/compare",
        &json!({ "a": side("uniform"), "b": side("walk:0.1") }),
    );
    assert_eq!(status, 200, "{lines:?}");
    for s in ["a", "b"] {
        let start = of_type(&lines, "start", s)[0];
        let done = of_type(&lines, "done", s)[0];
        assert_eq!(of_type(&lines, "repeat", s).len(), 4);
        let cli = sample_json(start["command"].as_str().unwrap());
        assert_eq!(
            without_times(&done["result"]),
            without_times(&cli),
            "side {s}"
        );
    }
    let v = &lines.last().unwrap()["verdict"];
    assert_eq!(v["lower"], "a", "{v}");
    assert_eq!(v["status"], "holds", "{v}");
    assert!(v["ratio"]["hi"].as_f64().unwrap() < 1.0, "{v}");
    assert!(
        v["text"]
            .as_str()
            .unwrap()
            .starts_with("A has the lower L1 error"),
        "{v}"
    );
}

/// Every bad request gets its status and a one-line message, and the
/// server goes on serving: a bad target is answered with the very message
/// `metro sample` prints for it.
#[test]
fn bad_requests_are_refused_with_one_line_and_stop_nothing() {
    let server = Server::start();
    let run = |settings: Value| server.lines("/api/run", &json!({ "settings": settings }));
    for target in ["x +* 2", "foo(x)", "x - 0.5", "0", ""] {
        let (status, lines) = run(json!({ "target": target, "domain": "0,1" }));
        assert_eq!(status, 400, "{target:?}");
        let out = Command::new(env!("CARGO_BIN_EXE_metro"))
            .args(["sample", "--target", target, "--domain", "0,1"])
            .output()
            .unwrap();
        let cli = String::from_utf8(out.stderr).unwrap();
        assert_eq!(
            format!("metro: {}", lines[0]["error"].as_str().unwrap()),
            cli.trim_end(),
            "{target:?}"
        );
    }
    let cases: Vec<(&str, Value, u16, &str)> = vec![
        (
            "/api/run",
            json!({ "settings": { "steps": 200_000_000u64 } }),
            400,
            "--steps must be at most 100000000",
        ),
        (
            "/api/run",
            json!({ "settings": { "chains": 65 } }),
            400,
            "--chains must be at most 64",
        ),
        (
            "/api/run",
            json!({ "settings": { "bins": 5000 } }),
            400,
            "--bins must be at most 2000",
        ),
        (
            "/api/run",
            json!({ "settings": { "repeat": 101 } }),
            400,
            "--repeat must be at most 100",
        ),
        (
            "/api/run",
            json!({ "settings": { "steps": 100_000_000u64, "chains": 64 } }),
            400,
            "above metro serve's bound",
        ),
        (
            "/api/run",
            json!({ "settings": { "steps": 0 } }),
            400,
            "--steps must be >= 1",
        ),
        (
            "/api/run",
            json!({ "settings": { "mutations": ["teleport"] } }),
            400,
            "--mutation \"teleport\"",
        ),
        (
            "/api/run",
            json!({ "settings": { "domain": "1,0" } }),
            400,
            "--domain \"1,0\"",
        ),
        (
            "/api/run",
            json!({ "settings": { "stepz": 5 } }),
            400,
            "unknown field `stepz`",
        ),
        (
            "/api/run",
            json!({ "settings": {}, "pause_ms": 5000 }),
            400,
            "pause_ms",
        ),
        ("/api/run", json!([1, 2]), 400, "the request is not valid"),
        (
            "/api/compare",
            json!({ "a": { "target": "x" }, "b": { "target": "x^2" }, }),
            400,
            "differ in --target",
        ),
        (
            "/api/compare",
            json!({ "a": {}, "b": {} }),
            400,
            "--repeat must be at least 2",
        ),
        (
            "/api/compare",
            json!({ "a": { "repeat": 2 }, "b": { "repeat": 2, "target": "x +" } }),
            400,
            "B: --target",
        ),
    ];
    for (path, body, status, needle) in cases {
        let (got, text) = server.request("POST", path, Some(&body.to_string()));
        assert_eq!(got, status, "{body}: {text}");
        let error = serde_json::from_str::<Value>(&text).unwrap()["error"]
            .as_str()
            .unwrap()
            .to_string();
        assert!(error.contains(needle), "{body}: {error:?} lacks {needle:?}");
        assert!(!error.contains('\n'), "{error:?}");
    }
    // A body above the bound, whatever it holds, and one that is not JSON.
    let big = "x".repeat(100_000);
    assert_eq!(server.request("POST", "/api/run", Some(&big)).0, 413);
    // A check answers whether settings would run, and as which command.
    let (status, text) =
        server.request("POST", "/api/check", Some(r#"{"settings": {"steps": 10}}"#));
    assert_eq!(status, 200, "{text}");
    let check: Value = serde_json::from_str(&text).unwrap();
    assert!(
        check["command"].as_str().unwrap().contains("--steps 10 "),
        "{check}"
    );
    let wrong_type = {
        let s = std::net::TcpStream::connect(("127.0.0.1", server.port)).unwrap();
        let mut s2 = s.try_clone().unwrap();
        use std::io::Write;
        write!(
            s2,
            "POST /api/run HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: text/plain\r\nContent-Length: 2\r\n\r\n{{}}"
        )
        .unwrap();
        Answer::read(s).status
    };
    assert_eq!(wrong_type, 415);
    // Another site's page (DNS rebinding) names its own host.
    let mut a = Answer::read(server.send("GET", "/", None, "Host: evil.example\r\n"));
    assert_eq!(a.status, 403);
    assert!(a.rest().contains("not this machine's loopback address"));
    assert_eq!(server.request("GET", "/api/run", None).0, 405);
    assert_eq!(server.request("POST", "/index.html", Some("{}")).0, 405);
    assert_eq!(server.request("GET", "/nothing", None).0, 404);
    // Still serving: the page and a small run.
    let (status, page) = server.request("GET", "/", None);
    assert_eq!(status, 200);
    assert!(page.contains("<canvas"));
    let (status, lines) = run(json!({ "steps": 2000 }));
    assert_eq!(status, 200);
    assert_eq!(lines.last().unwrap()["type"], "done");
}

/// A page that closes its connection stops its run at the next stop, and
/// at most `MAX_RUNS` (2) run at once: a third is refused with 503 and a
/// one-line reason, and runs again once a place is free.
#[test]
fn a_closed_page_stops_its_run_and_runs_are_bounded() {
    let server = Server::start();
    // 4 × 10⁸ mutations: tens of seconds if nobody stopped it.
    let long = json!({ "settings": { "steps": 100_000_000u64, "chains": 4 } }).to_string();
    let open = || {
        let mut a = Answer::read(server.send("POST", "/api/run", Some(&long), ""));
        assert_eq!(a.status, 200);
        assert!(a.line().unwrap().contains("\"start\""));
        assert!(a.line().unwrap().contains("\"progress\""));
        a
    };
    let first = open();
    let second = open();
    assert_eq!(server.runs(), 2);
    let (status, text) = server.request("POST", "/api/run", Some(&long));
    assert_eq!(status, 503, "{text}");
    assert!(text.contains("2 runs are going already"), "{text}");
    let t = Instant::now();
    drop(first);
    drop(second);
    while server.runs() > 0 {
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "the runs of closed pages still go after {:?}",
            t.elapsed()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!(
        "both runs stopped {:.0} ms after their pages closed",
        t.elapsed().as_secs_f64() * 1e3
    );
    let (status, lines) = server.lines("/api/run", &json!({ "settings": { "steps": 1000 } }));
    assert_eq!(status, 200);
    assert_eq!(lines.last().unwrap()["type"], "done");
}
