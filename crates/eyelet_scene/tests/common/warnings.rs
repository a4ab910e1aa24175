//! Warnings captured from `tracing` while a test's code runs, thread by thread.
//!
//! The scene's and the glTF loader's tests share this file (`eyelet_gltf`'s tests include
//! it by path: a crate both could depend on would need the scene crate to dev-depend on
//! one that depends on it).

use std::fmt::Write as _;

/// What `f` returns, and the warnings logged while it runs on this thread (a schedule runs
/// its systems here).
///
/// One global subscriber keeps each thread's warnings apart. A scoped subscriber
/// (`with_default`) is not enough: tests on other threads hit the same callsites with no
/// subscriber, and tracing may cache such a callsite as never enabled, so a warning would
/// go unseen now and then.
pub fn warnings_during<R>(f: impl FnOnce() -> R) -> (R, Vec<String>) {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        tracing::subscriber::set_global_default(Warnings)
            .expect("no other global subscriber in this test binary");
    });
    LOG.with(|log| log.borrow_mut().clear());
    let r = f();
    (r, LOG.with(|log| log.borrow_mut().drain(..).collect()))
}

thread_local! {
    /// This thread's captured warnings.
    static LOG: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A `tracing` subscriber that keeps each warning's fields as one line, per thread.
struct Warnings;

struct Line(String);

impl tracing::field::Visit for Line {
    fn record_debug(&mut self, field: &tracing::field::Field, value: &dyn std::fmt::Debug) {
        let _ = write!(self.0, "{}={value:?} ", field.name());
    }
}

impl tracing::Subscriber for Warnings {
    fn enabled(&self, metadata: &tracing::Metadata<'_>) -> bool {
        *metadata.level() <= tracing::Level::WARN
    }
    fn new_span(&self, _: &tracing::span::Attributes<'_>) -> tracing::span::Id {
        tracing::span::Id::from_u64(1)
    }
    fn record(&self, _: &tracing::span::Id, _: &tracing::span::Record<'_>) {}
    fn record_follows_from(&self, _: &tracing::span::Id, _: &tracing::span::Id) {}
    fn event(&self, event: &tracing::Event<'_>) {
        let mut line = Line(String::new());
        event.record(&mut line);
        LOG.with(|log| log.borrow_mut().push(line.0));
    }
    fn enter(&self, _: &tracing::span::Id) {}
    fn exit(&self, _: &tracing::span::Id) {}
}
