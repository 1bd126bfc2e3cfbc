//! `quadload worlds --seed S --count K --out DIR`: seeded worlds of the planner's families
//! (`quadload_planner::worlds`: windows, low windows from behind, ceilings over walls, low
//! walls, pillars, offset triangles, staircases, corridors) written as scenario files, one
//! `DIR/world-S-I-FAMILY.toml` per world and an index `DIR/worlds.csv` (`index,family,file`).
//! World `I` of seed `S` is the same file whatever `--count` is.

use std::path::PathBuf;

use quadload_cli::CliError;
use quadload_planner::worlds;

/// Arguments of `quadload worlds`.
#[derive(clap::Args, Debug, Clone)]
pub struct WorldsArgs {
    /// The seed (any unsigned 64-bit integer).
    #[arg(long)]
    pub seed: u64,
    /// How many worlds (0..COUNT); every eight consecutive ones hold each family once.
    #[arg(long, default_value_t = 8)]
    pub count: usize,
    /// The folder for the scenario files and worlds.csv.
    #[arg(long, default_value = "out/worlds")]
    pub out: PathBuf,
}

/// Writes the worlds and the index; returns the files written.
pub fn run(args: &WorldsArgs) -> Result<Vec<PathBuf>, CliError> {
    if args.count == 0 {
        return Err(CliError::bad_option("--count", "0", "is not >= 1"));
    }
    let io = |path: &PathBuf| {
        let path = path.clone();
        move |e: std::io::Error| CliError::io(&path, e)
    };
    std::fs::create_dir_all(&args.out).map_err(io(&args.out))?;
    let mut written = Vec::with_capacity(args.count + 1);
    let mut index = String::from("index,family,file\n");
    for i in 0..args.count {
        let world = worlds::world(args.seed, i)
            .map_err(|e| CliError::plan(format!("world {i} of seed {}", args.seed), e))?;
        let file = format!("{}.toml", world.name);
        let path = args.out.join(&file);
        std::fs::write(&path, &world.text).map_err(io(&path))?;
        index.push_str(&format!("{i},{},{file}\n", world.family.name()));
        written.push(path);
    }
    let path = args.out.join("worlds.csv");
    std::fs::write(&path, index).map_err(io(&path))?;
    written.push(path);
    Ok(written)
}
