//! Opening a report page in headless Chromium: its DOM after the page's
//! scripts ran, its console, and the check every report runs that each
//! figure drew something.

use std::path::Path;
use std::process::Command;

/// The installed Chromium's command, if one is.
pub fn find_chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|name| {
            Command::new("sh")
                .args(["-c", &format!("command -v {name}")])
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

fn chromium() -> &'static str {
    find_chromium().unwrap_or_else(|| {
        panic!("headless Chromium is needed for this test: `make test` installs it (apt-get install chromium)")
    })
}

/// Opens `report` in headless Chromium: its DOM after the page's scripts
/// ran, and the console lines Chromium logged.
pub fn open_in_chromium(report: &Path) -> (String, Vec<String>) {
    open_url_in_chromium(&format!("file://{}", report.display()))
}

/// Opens `url` in headless Chromium: its DOM after the page's scripts
/// ran, and the console lines Chromium logged.
pub fn open_url_in_chromium(url: &str) -> (String, Vec<String>) {
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=10000",
            &format!("--user-data-dir={}", profile.path().display()),
            "--dump-dom",
            url,
        ])
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let console = String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

/// Every figure of `report` drawn (the report's own check) and nothing on
/// the console; returns the DOM.
pub fn renders_cleanly(report: &Path, at_least: usize) -> String {
    let (dom, console) = open_in_chromium(report);
    assert!(
        console.is_empty(),
        "{}: console: {console:?}",
        report.display()
    );
    let rendered = dom
        .split("data-figures-rendered=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap_or_else(|| panic!("{}: the figure check did not run", report.display()));
    let (n, total) = rendered.split_once(" of ").unwrap();
    let (n, total): (usize, usize) = (n.parse().unwrap(), total.parse().unwrap());
    assert!(
        n == total && n >= at_least,
        "{}: {rendered} figures rendered",
        report.display()
    );
    dom
}
