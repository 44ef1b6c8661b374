//! `mediabench list`: catalogue scenes, profiles, switches, experiments.

use anyhow::Result;
use mediabench::error::BadInput;
use mediabench::sampling::profile::{switch_table_markdown, ProfileId};
use mediabench::scene::catalogue;

pub fn run(what: &str) -> Result<u8> {
    match what {
        "scenes" => {
            for s in catalogue::all().map_err(|e| BadInput(e.to_string()))? {
                println!("{:<24} [{}] {}", s.name, s.tags.join(","), s.description);
            }
        }
        "profiles" => {
            for p in ProfileId::ALL {
                println!("{:<10} {}", p.name(), p.description());
            }
        }
        "switches" => print!("{}", switch_table_markdown()),
        "columns" => print!("{}", mediabench::report::columns::markdown()),
        "experiments" => {
            for e in mediabench::experiment::embedded() {
                println!("{:<16} {}", e.name, e.path);
            }
        }
        other => {
            return Err(BadInput(format!(
                "cannot list `{other}` (allowed: scenes, profiles, switches, experiments, columns)"
            ))
            .into())
        }
    }
    Ok(0)
}
