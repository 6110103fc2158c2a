//! The findings of one run, at most [`Limits::max_findings_per_check`] per
//! check and stream, then one finding that counts the rest.

use std::collections::HashMap;
use std::path::Path;

use super::{Finding, Limits, Severity};
use crate::model::Stream;

/// Gathers one run's findings, counting those beyond the cap.
pub(super) struct Collector<'a> {
    file: &'a Path,
    run_id: Option<&'a str>,
    pub(super) limits: Limits,
    per_check: HashMap<(&'static str, Option<Stream>), usize>,
    findings: Vec<Finding>,
}

impl<'a> Collector<'a> {
    pub(super) fn new(file: &'a Path, run_id: Option<&'a str>, limits: Limits) -> Self {
        Collector {
            file,
            run_id,
            limits,
            per_check: HashMap::new(),
            findings: vec![],
        }
    }

    pub(super) fn add(
        &mut self,
        severity: Severity,
        check: &'static str,
        stream: Option<Stream>,
        index: Option<usize>,
        message: String,
    ) {
        let n = self.per_check.entry((check, stream)).or_insert(0);
        *n += 1;
        if *n <= self.limits.max_findings_per_check {
            self.findings.push(Finding {
                severity,
                file: self.file.to_path_buf(),
                run_id: self.run_id.map(str::to_string),
                stream,
                index,
                check,
                message,
            });
        }
    }

    pub(super) fn finish(mut self) -> Vec<Finding> {
        let mut extra: Vec<_> = self
            .per_check
            .iter()
            .filter(|(_, &n)| n > self.limits.max_findings_per_check)
            .map(|(&(check, stream), &n)| (check, stream, n))
            .collect();
        extra.sort();
        for (check, stream, n) in extra {
            let severity = self
                .findings
                .iter()
                .find(|f| f.check == check && f.stream == stream)
                .map_or(Severity::Error, |f| f.severity);
            self.findings.push(Finding {
                severity,
                file: self.file.to_path_buf(),
                run_id: self.run_id.map(str::to_string),
                stream,
                index: None,
                check,
                message: format!(
                    "{} more like the above not listed",
                    n - self.limits.max_findings_per_check
                ),
            });
        }
        self.findings
    }
}
