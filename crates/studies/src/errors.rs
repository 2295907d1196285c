//! Errors as the command line prints them.

/// The error and its causes, outermost first, joined by `: `, each cause once: an error
/// whose message already ends with its source's message (`"...: {source}"`, or
/// `#[error("{0}")]`) gives only what it adds.
pub fn error_chain(e: &anyhow::Error) -> String {
    let messages: Vec<String> = e.chain().map(ToString::to_string).collect();
    let mut parts: Vec<&str> = Vec::new();
    for (i, m) in messages.iter().enumerate() {
        let own = match messages.get(i + 1) {
            Some(next) => m.strip_suffix(next.as_str()).map_or(m.as_str(), |head| head.strip_suffix(": ").unwrap_or(head)),
            None => m.as_str(),
        };
        if !own.is_empty() {
            parts.push(own);
        }
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::error_chain;

    #[derive(Debug, thiserror::Error)]
    #[error("scenario file x.toml: {source}")]
    struct Outer {
        source: Inner,
    }

    #[derive(Debug, thiserror::Error)]
    #[error("invalid liquid.viscosity = NaN Pa·s")]
    struct Inner;

    /// A cause interpolated by its parent's message and also its `source()` is printed once.
    #[test]
    fn each_cause_is_printed_once() {
        let e = anyhow::Error::new(Outer { source: Inner }).context("running");
        assert_eq!(error_chain(&e), "running: scenario file x.toml: invalid liquid.viscosity = NaN Pa·s");
        let plain = anyhow::anyhow!("no such preset").context("loading");
        assert_eq!(error_chain(&plain), "loading: no such preset");
    }
}
