//! One function per subcommand. Each returns the exit code on success.

mod bench;
mod compare;
mod defaults;
mod export;
mod list;
mod reference;
mod replay;
mod report;
mod run;
mod show;
mod verify;

use crate::cli::{Command, MethodArgs};
use anyhow::Result;
use mediabench::error::BadInput;
use mediabench::sampling::MethodConfig;

/// Runs one subcommand.
pub fn dispatch(cmd: Command) -> Result<u8> {
    // Bars on stderr, drawn only when it is a terminal.
    mediabench::progress::enable(true);
    match cmd {
        Command::Run(a) => run::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Defaults(a) => defaults::run(a),
        Command::List { what } => list::run(&what),
        Command::Show(a) => show::run(a),
        Command::Reference(a) => reference::run(a),
        Command::Report(a) => report::run(a),
        Command::Export(a) => export::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Bench { blocks, rays } => bench::run(blocks.max(1), rays.max(1)),
        Command::Merge { dirs, out } => {
            let m = mediabench::merge::merge(&dirs, &out).map_err(|e| match e {
                mediabench::merge::MergeError::Input(msg) => anyhow::Error::new(BadInput(msg)),
                other => anyhow::Error::new(other),
            })?;
            mediabench::compare::proposals::write(&out).map_err(|e| match e {
                mediabench::compare::CompareError::Input(msg) => anyhow::Error::new(BadInput(msg)),
                other => anyhow::Error::new(other),
            })?;
            println!(
                "merged {} shards: {} cells -> {}",
                dirs.len(),
                m.cells,
                out.display()
            );
            Ok(0)
        }
    }
}

/// 2 for bad input anywhere in the error chain, 3 for everything else.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if is_bad_input(e.as_ref()) {
        2
    } else {
        3
    }
}

/// True when `e` or anything in its source chain is bad input.
fn is_bad_input(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cur: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(err) = cur {
        if err.is::<BadInput>()
            || err.is::<mediabench::input::InputError>()
            || err.is::<mediabench::sampling::PlanError>()
            || err.is::<mediabench::sampling::settings::KeywordError>()
            || err.is::<mediabench::sampling::SwitchError>()
            || matches!(
                err.downcast_ref::<mediabench::driver::DriverError>(),
                Some(mediabench::driver::DriverError::Unwritable { .. })
            )
        {
            return true;
        }
        cur = err.source();
    }
    false
}

/// Builds the method configuration the shared options describe.
pub fn method_config(m: &MethodArgs) -> Result<MethodConfig> {
    Ok(
        MethodConfig::from_parts(&m.profile, &m.pov_version, &m.set, &m.switch)
            .map_err(BadInput)?,
    )
}
