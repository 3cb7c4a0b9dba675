//! The CLI's face of [`flexhex::scenario::Progress`]: an indicatif progress bar on standard
//! error (hidden with `--json` or when asked to be quiet).

use flexhex::scenario::Progress;

/// A progress bar drawing the library's progress reports: `LABEL [bar] pos/len (eta)`.
pub struct Bar {
    bar: indicatif::ProgressBar,
    quiet: bool,
}

impl Bar {
    /// A bar that draws (on standard error) unless `quiet`.
    pub fn new(quiet: bool) -> Self {
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(0)
        };
        Self { bar, quiet }
    }
}

impl Progress for Bar {
    fn start(&self, label: &str, total: u64) {
        if self.quiet {
            return;
        }
        self.bar.reset();
        self.bar.set_length(total);
        self.bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{label} [{{bar:40}}] {{pos}}/{{len}} ({{eta}})"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
    }

    fn advance(&self, n: u64) {
        self.bar.inc(n);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
