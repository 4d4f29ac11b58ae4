//! The campaign runner: encounters in chunks, each chunk flown in parallel
//! with rayon, written to the CSV in index order and flushed, so a killed
//! campaign leaves a valid partial file that [`RunOptions::resume`] continues.

use crate::config::{Campaign, Method};
use crate::encounter::{generate, Encounter};
use crate::fly::{Flyer, Outcome};
use crate::recorded::{load, RecordedEncounter};
use evade_core::DVec3;
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use thiserror::Error;

/// Name of the per-encounter results file in the output directory.
pub const ENCOUNTERS_CSV: &str = "encounters.csv";
/// Name of the resolved campaign file in the output directory.
pub const CAMPAIGN_TOML: &str = "campaign.toml";
/// Name of the file that says which recorded pair each recorded row is.
pub const RECORDED_CSV: &str = "recorded.csv";

/// A campaign that could not run or resume.
#[derive(Debug, Error)]
pub enum RunError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// The existing results do not belong to this campaign or are damaged.
    #[error("cannot resume from {path}: {message}")]
    Resume {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A recorded encounter file could not be used.
    #[error("recorded encounter: {0}")]
    Recorded(String),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Threads(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// One encounter's row: its geometry and every method's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Encounter index.
    pub index: u64,
    /// Importance weight.
    pub weight: f64,
    /// Designed unequipped miss distance, m.
    pub miss_distance: f64,
    /// Horizontal part of the designed miss vector, m.
    pub horizontal_miss: f64,
    /// Vertical part of the designed miss vector, m.
    pub vertical_miss: f64,
    /// Intruder heading relative to the ownship's, deg.
    pub relative_heading_deg: f64,
    /// Bearing of the relative velocity from the ownship's heading, deg.
    pub approach_bearing_deg: f64,
    /// Elevation of the relative velocity, deg.
    pub approach_elevation_deg: f64,
    /// Time to the designed closest point of approach, s.
    pub time_to_cpa: f64,
    /// Relative speed at the start, m/s.
    pub relative_speed: f64,
    /// Whether the intruder manoeuvres.
    pub manoeuvre: bool,
    /// One outcome per method, in the campaign's method order.
    pub outcomes: Vec<Outcome>,
}

const GEOMETRY: [&str; 11] = [
    "index",
    "weight",
    "miss_distance",
    "horizontal_miss",
    "vertical_miss",
    "relative_heading_deg",
    "approach_bearing_deg",
    "approach_elevation_deg",
    "time_to_cpa",
    "relative_speed",
    "manoeuvre",
];

const OUTCOME: [&str; 8] = [
    "min_separation",
    "t_min_separation",
    "hit",
    "clearance_violation",
    "alert",
    "deflection_deg",
    "max_deflection_deg",
    "ke_change",
];

/// The CSV header for `methods`: the geometry, then `METHOD.metric` columns.
pub fn header(methods: &[Method]) -> String {
    let mut cols: Vec<String> = GEOMETRY.iter().map(|s| s.to_string()).collect();
    for m in methods {
        for o in OUTCOME {
            cols.push(format!("{}.{o}", m.name()));
        }
    }
    cols.join(",")
}

fn b(x: bool) -> &'static str {
    if x {
        "1"
    } else {
        "0"
    }
}

impl Row {
    /// The row of encounter `enc` with `outcomes`.
    pub fn new(enc: &Encounter, outcomes: Vec<Outcome>) -> Self {
        Self {
            index: enc.index,
            weight: enc.weight,
            miss_distance: enc.miss_distance,
            horizontal_miss: enc.horizontal_miss,
            vertical_miss: enc.vertical_miss,
            relative_heading_deg: enc.relative_heading_deg,
            approach_bearing_deg: enc.approach_bearing_deg,
            approach_elevation_deg: enc.approach_elevation_deg,
            time_to_cpa: enc.time_to_cpa,
            relative_speed: enc.relative_speed(),
            manoeuvre: enc.manoeuvre.is_some(),
            outcomes,
        }
    }

    /// The row of recorded encounter `rec` with `outcomes` (the first being
    /// `none`'s): weight 1; the "designed" miss distance, its parts and the
    /// time to the closest point are those of the recording (the `none`
    /// flight); bearings and headings are from the start, relative to the
    /// ownship's heading.
    pub fn recorded(rec: &RecordedEncounter, outcomes: Vec<Outcome>) -> Self {
        let (_, va) = rec.own_at(rec.start);
        let (_, vb) = rec.intruder_at(rec.start);
        let none = outcomes.first().copied();
        let t_cpa = none.map_or(0.0, |o| o.t_min_separation);
        let (pa, _) = rec.own_at(rec.start + t_cpa);
        let (pb, _) = rec.intruder_at(rec.start + t_cpa);
        let miss = pa - pb;
        let heading = |v: DVec3| libm::atan2(v.x, v.y).to_degrees();
        let v_rel = va - vb;
        Self {
            index: rec.index,
            weight: 1.0,
            miss_distance: none.map_or(miss.length(), |o| o.min_separation),
            horizontal_miss: libm::hypot(miss.x, miss.y),
            vertical_miss: miss.z,
            relative_heading_deg: (heading(vb) - heading(va)).rem_euclid(360.0),
            approach_bearing_deg: (heading(v_rel) - heading(va)).rem_euclid(360.0),
            approach_elevation_deg: libm::atan2(v_rel.z, libm::hypot(v_rel.x, v_rel.y))
                .to_degrees(),
            time_to_cpa: t_cpa,
            relative_speed: v_rel.length(),
            manoeuvre: rec.manoeuvres(),
            outcomes,
        }
    }

    /// The row's fields in the order of [`header`]. Numbers are written in
    /// Rust's shortest round-trip form, so parsing gives back the same bits.
    pub fn fields(&self) -> Vec<String> {
        let mut f = Vec::with_capacity(GEOMETRY.len() + OUTCOME.len() * self.outcomes.len());
        self.each_field(|x| f.push(x.to_string()));
        f
    }

    /// The row as one CSV line (no newline).
    pub fn to_csv(&self) -> String {
        self.fields().join(",")
    }

    /// Calls `f` with each field in the order of [`header`].
    fn each_field(&self, mut f: impl FnMut(&dyn std::fmt::Display)) {
        f(&self.index);
        for x in [
            self.weight,
            self.miss_distance,
            self.horizontal_miss,
            self.vertical_miss,
            self.relative_heading_deg,
            self.approach_bearing_deg,
            self.approach_elevation_deg,
            self.time_to_cpa,
            self.relative_speed,
        ] {
            f(&x);
        }
        f(&b(self.manoeuvre));
        for o in &self.outcomes {
            f(&o.min_separation);
            f(&o.t_min_separation);
            f(&b(o.hit));
            f(&b(o.violation));
            f(&b(o.alert));
            f(&o.deflection_deg);
            f(&o.max_deflection_deg);
            f(&o.ke_change);
        }
    }

    /// Parses the fields of a row written by [`Row::fields`] for `methods`
    /// methods; every number must be finite (and distances not negative).
    pub fn from_fields<'a>(
        f: impl Iterator<Item = &'a str>,
        methods: usize,
    ) -> Result<Self, String> {
        let f: Vec<&str> = f.collect();
        let want = GEOMETRY.len() + OUTCOME.len() * methods;
        if f.len() != want {
            return Err(format!("{} fields, expected {want}", f.len()));
        }
        let column = |i: usize| -> String {
            if i < GEOMETRY.len() {
                GEOMETRY[i].to_string()
            } else {
                OUTCOME[(i - GEOMETRY.len()) % OUTCOME.len()].to_string()
            }
        };
        let num = |i: usize| -> Result<f64, String> {
            match f[i].parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(format!("{} is not a finite number: {:?}", column(i), f[i])),
            }
        };
        let distance = |i: usize| -> Result<f64, String> {
            let x = num(i)?;
            if x >= 0.0 {
                Ok(x)
            } else {
                Err(format!("{} is negative: {x}", column(i)))
            }
        };
        let flag = |i: usize| -> Result<bool, String> {
            match f[i] {
                "0" => Ok(false),
                "1" => Ok(true),
                x => Err(format!("{} is not 0 or 1: {x:?}", column(i))),
            }
        };
        let index = f[0]
            .parse::<u64>()
            .map_err(|_| format!("index is not an integer: {:?}", f[0]))?;
        let mut outcomes = Vec::with_capacity(methods);
        for m in 0..methods {
            let o = GEOMETRY.len() + OUTCOME.len() * m;
            outcomes.push(Outcome {
                min_separation: distance(o)?,
                t_min_separation: num(o + 1)?,
                hit: flag(o + 2)?,
                violation: flag(o + 3)?,
                alert: flag(o + 4)?,
                deflection_deg: num(o + 5)?,
                max_deflection_deg: num(o + 6)?,
                ke_change: num(o + 7)?,
            });
        }
        Ok(Self {
            index,
            weight: distance(1)?,
            miss_distance: distance(2)?,
            horizontal_miss: num(3)?,
            vertical_miss: num(4)?,
            relative_heading_deg: num(5)?,
            approach_bearing_deg: num(6)?,
            approach_elevation_deg: num(7)?,
            time_to_cpa: num(8)?,
            relative_speed: distance(9)?,
            manoeuvre: flag(10)?,
            outcomes,
        })
    }

    /// Parses a line written by [`Row::to_csv`] for `methods` methods.
    pub fn parse(line: &str, methods: usize) -> Result<Self, String> {
        Self::from_fields(line.split(','), methods)
    }
}

/// Called after every chunk with (encounters done, encounters in all).
pub type Progress = std::sync::Arc<dyn Fn(u64, u64) + Send + Sync>;

/// Name of the file of per-chunk checksums beside `encounters.csv`.
pub const CHUNKS_FILE: &str = "encounters.chunks";
/// Name of the file that says which shard a directory holds.
pub const SHARD_FILE: &str = "shard.json";

/// One of `count` parts of a campaign, split by encounter index: shard `i`
/// flies encounters `⌊N·i/K⌋ .. ⌊N·(i+1)/K⌋` (N every encounter, generated
/// and recorded). Encounters are seeded by index, so the shards together are
/// exactly the campaign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which part, 0-based.
    pub index: u64,
    /// How many parts.
    pub count: u64,
}

impl Shard {
    /// Parses `i/K` (0 ≤ i < K).
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("--shard {text:?}: expected i/K with 0 <= i < K, e.g. 0/4");
        let (i, k) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = k.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// The encounter indices of this shard of a campaign of `total`.
    pub fn range(&self, total: u64) -> (u64, u64) {
        let at = |k: u64| ((total as u128 * k as u128) / self.count as u128) as u64;
        (at(self.index), at(self.index + 1))
    }
}

/// How to run a campaign.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Output directory (created); None keeps the results in memory only.
    pub out_dir: Option<PathBuf>,
    /// Continue the results already in the output directory (verified
    /// first: see [`run`]).
    pub resume: bool,
    /// Start afresh over results already in the output directory (without
    /// it, and without `resume`, they are refused).
    pub force: bool,
    /// Worker threads; None uses rayon's default (one per core).
    pub threads: Option<usize>,
    /// Fly only this part of the campaign.
    pub shard: Option<Shard>,
    /// Told the progress after every chunk (the front end draws it).
    pub progress: Option<Progress>,
}

impl std::fmt::Debug for RunOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("out_dir", &self.out_dir)
            .field("resume", &self.resume)
            .field("force", &self.force)
            .field("threads", &self.threads)
            .field("shard", &self.shard)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

/// Most worker threads accepted (more only cost start-up time).
pub const MAX_THREADS: usize = 1024;

/// Flies every method of `campaign` on encounter `index`.
pub fn fly_encounter(campaign: &Campaign, flyer: &Flyer, methods: &[Method], index: u64) -> Row {
    let enc = generate(campaign, index);
    let outcomes = methods.iter().map(|&m| flyer.fly(&enc, m)).collect();
    Row::new(&enc, outcomes)
}

/// Flies every method on recorded encounter `rec` (`methods` starting with
/// `none`; `flyer` made by [`Flyer::recorded`]).
pub fn fly_recorded(flyer: &Flyer, methods: &[Method], rec: &RecordedEncounter) -> Row {
    let outcomes = methods
        .iter()
        .map(|&m| flyer.fly_recorded(rec, m))
        .collect();
    Row::recorded(rec, outcomes)
}

/// The recorded encounters of `campaign` (indexed after its generated
/// ones).
pub fn recorded_encounters(campaign: &Campaign) -> Result<Vec<RecordedEncounter>, RunError> {
    load(&campaign.recorded.files, campaign.encounters).map_err(RunError::Recorded)
}

/// The `recorded.csv` text: which file and aircraft each recorded row is.
pub fn recorded_csv(campaign: &Campaign, recorded: &[RecordedEncounter]) -> String {
    let mut s = String::from("index,file,ownship,intruder,start_s,end_s,protected_radius\n");
    for r in recorded {
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.index,
            r.file.replace(',', ";"),
            r.ownship.name.replace(',', ";"),
            r.intruder.name.replace(',', ";"),
            r.start,
            r.end,
            campaign.recorded.protected_radius
        ));
    }
    s
}

/// The campaign file with the encounter count left out: what must agree for
/// a resume.
fn identity(toml: &str) -> String {
    toml.lines()
        .filter(|l| !l.starts_with("encounters ="))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A checksum of bytes (64-bit FNV-1a): detects any edit of a chunk.
fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Reads and verifies the rows of an existing results file: the header must
/// match the methods; every chunk recorded in the checksum file must have
/// its checksum (so no row was edited); rows are parsed strictly (finite
/// numbers, flags 0/1, consecutive indices from `first`). Rows written after
/// the last recorded chunk (a kill between a chunk and its checksum) are not
/// trusted and are flown again. Returns the rows and the byte length of the
/// verified prefix.
fn read_existing(
    csv_path: &Path,
    chunks_path: &Path,
    methods: &[Method],
    first: u64,
) -> Result<(Vec<Row>, u64), RunError> {
    let bad = |message: String| RunError::Resume {
        path: csv_path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(csv_path).map_err(io(csv_path))?;
    let chunks = match std::fs::read_to_string(chunks_path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(io(chunks_path)(e)),
    };
    let header_end = bytes
        .iter()
        .position(|&b| b == b'\n')
        .ok_or_else(|| bad("no header line".into()))?;
    if std::str::from_utf8(&bytes[..header_end]).ok() != Some(header(methods).as_str()) {
        return Err(bad(
            "the header does not match this campaign's methods".into()
        ));
    }
    let mut verified = header_end as u64 + 1;
    for (k, line) in chunks.lines().enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let parsed = (f.len() == 3)
            .then(|| {
                Some((
                    f[0].parse::<u64>().ok()?,
                    f[1].parse::<u64>().ok()?,
                    u64::from_str_radix(f[2], 16).ok()?,
                ))
            })
            .flatten();
        let Some((from, to, sum)) = parsed else {
            return Err(RunError::Resume {
                path: chunks_path.to_path_buf(),
                message: format!("line {}: not a chunk record", k + 1),
            });
        };
        if from != verified || to < from || to > bytes.len() as u64 {
            return Err(bad(format!(
                "chunk {} (bytes {from}..{to}) does not follow the verified part (byte {verified}) or runs past the end of the file",
                k + 1
            )));
        }
        if checksum(&bytes[from as usize..to as usize]) != sum {
            return Err(bad(format!(
                "chunk {} (bytes {from}..{to}) does not match its checksum: the file was modified",
                k + 1
            )));
        }
        verified = to;
    }
    let mut rows = Vec::new();
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(&bytes[header_end + 1..verified as usize]);
    for (k, rec) in rd.records().enumerate() {
        let line = k + 2;
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let row = Row::from_fields(rec.iter(), methods.len())
            .map_err(|e| bad(format!("line {line}: {e}")))?;
        let want = first + rows.len() as u64;
        if row.index != want {
            return Err(bad(format!(
                "line {line} has index {}, expected {want}",
                row.index
            )));
        }
        rows.push(row);
    }
    Ok((rows, verified))
}

/// Rows of `rows` recomputed on resume to check that they belong to this
/// campaign and this build: the first, the last and two between.
fn sample_rows(n: usize) -> Vec<usize> {
    let mut k: Vec<usize> = [0, n / 3, (2 * n) / 3, n.saturating_sub(1)]
        .into_iter()
        .filter(|&i| i < n)
        .collect();
    k.dedup();
    k
}

/// The pool a campaign's work runs on: `threads` threads (1 to
/// [`MAX_THREADS`]; refused otherwise), or one per core.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, RunError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 || t > MAX_THREADS {
            return Err(RunError::Threads(format!(
                "--threads {t}: use 1 to {MAX_THREADS} (this machine has {})",
                std::thread::available_parallelism().map_or(1, |n| n.get())
            )));
        }
        b = b.num_threads(t);
    }
    b.build().map_err(|e| RunError::Threads(e.to_string()))
}

/// Runs `campaign` (or its `options.shard`) and returns one row per
/// encounter in index order. Results do not depend on the number of
/// threads: every encounter is generated from its own seed and flown alone.
///
/// With an output directory, rows stream to `encounters.csv` chunk by chunk,
/// each chunk followed by its checksum in `encounters.chunks`, so a killed
/// campaign loses only what was flown after its last complete chunk (the
/// threads take encounters in index order, so that is the chunk in flight
/// and the few encounters flown ahead of it). A resume verifies what it
/// reuses before it continues: the campaign file must be the same (only
/// `encounters` may grow), every chunk its checksum, every row parse
/// strictly, and a sample of rows is flown again and must come out
/// identical; results for more encounters than asked are refused, never
/// truncated. Without `resume`, existing results are refused unless `force`.
pub fn run(campaign: &Campaign, options: &RunOptions) -> Result<Vec<Row>, RunError> {
    let pool = thread_pool(options.threads)?;
    let methods = campaign.method_list();
    let flyer = Flyer::new(campaign);
    let recorded = recorded_encounters(campaign)?;
    let recorded_flyer = Flyer::recorded(campaign);
    let generated = campaign.encounters;
    let total = generated + recorded.len() as u64;
    let (first, last) = match options.shard {
        Some(s) => s.range(total),
        None => (0, total),
    };
    let fly = |i: u64| -> Row {
        if i < generated {
            fly_encounter(campaign, &flyer, &methods, i)
        } else {
            fly_recorded(
                &recorded_flyer,
                &methods,
                &recorded[(i - generated) as usize],
            )
        }
    };
    let mut rows: Vec<Row> = Vec::new();
    let mut writer: Option<ChunkWriter> = None;
    if let Some(dir) = &options.out_dir {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let toml_path = dir.join(CAMPAIGN_TOML);
        let csv_path = dir.join(ENCOUNTERS_CSV);
        let chunks_path = dir.join(CHUNKS_FILE);
        let shard_path = dir.join(SHARD_FILE);
        let toml = campaign.to_toml();
        let shard_json = serde_json::to_string(&options.shard).unwrap_or_default();
        if csv_path.exists() && !options.resume && !options.force {
            return Err(RunError::Resume {
                path: csv_path,
                message: "results are already here: add --resume to continue them, --force to start afresh, or choose another --out".into(),
            });
        }
        let resuming = options.resume && csv_path.exists();
        let mut kept = None;
        if resuming {
            let old = std::fs::read_to_string(&toml_path).map_err(|_| RunError::Resume {
                path: toml_path.clone(),
                message: "campaign.toml is missing or unreadable: the results cannot be told to belong to this campaign".into(),
            })?;
            // Recorded rows are indexed after the generated ones: with
            // recorded files the count must not change either.
            let same = if recorded.is_empty() && options.shard.is_none() {
                identity(&old) == identity(&toml)
            } else {
                old == toml
            };
            if !same {
                return Err(RunError::Resume {
                    path: toml_path,
                    message:
                        "the campaign differs from the one that wrote the results \
                              (only `encounters` may change, and not with recorded files or shards)"
                            .into(),
                });
            }
            let old_shard = std::fs::read_to_string(&shard_path).unwrap_or_else(|_| "null".into());
            if old_shard.trim() != shard_json {
                return Err(RunError::Resume {
                    path: shard_path,
                    message: format!(
                        "the results are of shard {}, not {shard_json}",
                        old_shard.trim()
                    ),
                });
            }
            let (existing, valid) = read_existing(&csv_path, &chunks_path, &methods, first)?;
            if first + existing.len() as u64 > last {
                return Err(RunError::Resume {
                    path: csv_path,
                    message: format!(
                        "the results hold {} encounters, more than the {} asked: resume with --encounters {} or more (results are never truncated)",
                        existing.len(),
                        last - first,
                        existing.len() as u64 + first
                    ),
                });
            }
            for k in sample_rows(existing.len()) {
                let again = fly(existing[k].index);
                if again.to_csv() != existing[k].to_csv() {
                    return Err(RunError::Resume {
                        path: csv_path,
                        message: format!(
                            "encounter {} flown again differs from its row on line {}: the results were written by another campaign or build",
                            existing[k].index,
                            k + 2
                        ),
                    });
                }
            }
            kept = Some((existing, valid));
        }
        let (file, start) = match kept {
            Some((existing, valid)) => {
                let mut file = OpenOptions::new()
                    .read(true)
                    .write(true)
                    .open(&csv_path)
                    .map_err(io(&csv_path))?;
                // Drop only what was not verified (a chunk cut by a kill).
                file.set_len(valid).map_err(io(&csv_path))?;
                file.seek(SeekFrom::End(0)).map_err(io(&csv_path))?;
                rows = existing;
                (file, valid)
            }
            None => {
                let mut file = File::create(&csv_path).map_err(io(&csv_path))?;
                let head = format!("{}\n", header(&methods));
                file.write_all(head.as_bytes()).map_err(io(&csv_path))?;
                std::fs::write(&chunks_path, "").map_err(io(&chunks_path))?;
                (file, head.len() as u64)
            }
        };
        let chunks = OpenOptions::new()
            .append(true)
            .create(true)
            .open(&chunks_path)
            .map_err(io(&chunks_path))?;
        evade_sim::files::write_text(&toml_path, &toml).map_err(io(&toml_path))?;
        evade_sim::files::write_text(&shard_path, &shard_json).map_err(io(&shard_path))?;
        if !recorded.is_empty() {
            let p = dir.join(RECORDED_CSV);
            evade_sim::files::write_text(&p, &recorded_csv(campaign, &recorded)).map_err(io(&p))?;
        }
        writer = Some(ChunkWriter {
            csv: BufWriter::new(file),
            csv_path,
            chunks,
            chunks_path,
            offset: start,
        });
    }
    if let Some(p) = &options.progress {
        p(rows.len() as u64, last - first);
    }
    let chunk = campaign.chunk.max(1) as u64;
    let start = first + rows.len() as u64;
    if start >= last {
        return Ok(rows);
    }
    // Every thread of the pool takes the next encounter in index order as
    // soon as it has flown one, with no barrier between chunks (a chunk's
    // last encounter would otherwise leave the other threads idle). The
    // rows are put back in order, and the thread that completes the next
    // chunk to write writes it (and any complete ones after it). The
    // chunks, their rows and their bytes are those of a run that flies one
    // chunk at a time.
    struct Written {
        pending: BTreeMap<u64, Row>,
        next: u64,
        failed: Option<RunError>,
    }
    let taken = AtomicU64::new(start);
    let state = Mutex::new((
        Written {
            pending: BTreeMap::new(),
            next: start,
            failed: None,
        },
        &mut rows,
        writer.as_mut(),
    ));
    pool.broadcast(|_| {
        'flying: loop {
            let i = taken.fetch_add(1, Ordering::Relaxed);
            if i >= last {
                break;
            }
            let row = fly(i);
            let Ok(mut guard) = state.lock() else {
                break;
            };
            let (written, rows, writer) = &mut *guard;
            // After a failed write the others stop once the encounter each
            // is flying is done.
            if written.failed.is_some() {
                break;
            }
            written.pending.insert(i, row);
            loop {
                let (next, end) = (written.next, (written.next + chunk).min(last));
                if next >= last || written.pending.range(next..end).count() as u64 != end - next {
                    break;
                }
                let done: Vec<Row> = (next..end)
                    .filter_map(|k| written.pending.remove(&k))
                    .collect();
                if let Some(w) = writer.as_deref_mut() {
                    if let Err(e) = w.write(&done) {
                        written.failed = Some(e);
                        break 'flying;
                    }
                }
                rows.extend(done);
                written.next = end;
                if let Some(p) = &options.progress {
                    p(end - first, last - first);
                }
            }
        }
    });
    let (written, _, _) = state.into_inner().unwrap_or_else(|e| e.into_inner());
    if let Some(e) = written.failed {
        return Err(e);
    }
    Ok(rows)
}

/// The CSV lines of `rows` (no header), for a chunk of `path`. Each field
/// is formatted into one buffer and handed to the writer as bytes (the
/// bytes of `write_record(row.fields())`, without a string per field).
fn chunk_text(rows: &[Row], path: &Path) -> Result<Vec<u8>, RunError> {
    use std::fmt::Write as _;
    let mut text = Vec::new();
    {
        let mut c = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(&mut text);
        let mut field = String::new();
        let mut failed = None;
        for r in rows {
            r.each_field(|x| {
                field.clear();
                // Formatting into a `String` cannot fail.
                let _ = write!(field, "{x}");
                if let Err(e) = c.write_field(&field) {
                    failed.get_or_insert(e);
                }
            });
            if let Some(e) = failed.take() {
                return Err(io(path)(std::io::Error::other(e)));
            }
            c.write_record(None::<&[u8]>)
                .map_err(|e| io(path)(std::io::Error::other(e)))?;
        }
        c.flush().map_err(io(path))?;
    }
    Ok(text)
}

/// Where a run writes its chunks: encounters.csv (its length so far,
/// `offset`) and the chunks file beside it.
struct ChunkWriter {
    csv: BufWriter<File>,
    csv_path: PathBuf,
    chunks: File,
    chunks_path: PathBuf,
    offset: u64,
}

impl ChunkWriter {
    /// Appends the rows of one chunk to encounters.csv, then its byte range
    /// and checksum to the chunks file; an error names the file that failed.
    fn write(&mut self, done: &[Row]) -> Result<(), RunError> {
        let text = chunk_text(done, &self.csv_path)?;
        self.csv.write_all(&text).map_err(io(&self.csv_path))?;
        self.csv.flush().map_err(io(&self.csv_path))?;
        let to = self.offset + text.len() as u64;
        writeln!(
            self.chunks,
            "{},{},{:016x}",
            self.offset,
            to,
            checksum(&text)
        )
        .map_err(io(&self.chunks_path))?;
        self.chunks.flush().map_err(io(&self.chunks_path))?;
        self.offset = to;
        Ok(())
    }
}

/// Writes `rows` (every encounter of `campaign`, in index order) as a
/// results directory `dir` that [`run`] could have written: campaign.toml,
/// encounters.csv with its chunk checksums, no shard (a merge's output, and
/// resumable like any run).
pub fn write_results(dir: &Path, campaign: &Campaign, rows: &[Row]) -> Result<(), RunError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let methods = campaign.method_list();
    let csv_path = dir.join(ENCOUNTERS_CSV);
    let mut body = format!("{}\n", header(&methods)).into_bytes();
    let mut chunks = String::new();
    for part in rows.chunks(campaign.chunk.max(1)) {
        let from = body.len();
        let text = chunk_text(part, &csv_path)?;
        body.extend_from_slice(&text);
        chunks.push_str(&format!("{from},{},{:016x}\n", body.len(), checksum(&text)));
    }
    let w = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        evade_sim::files::write_atomic(&p, |f| f.write_all(bytes)).map_err(io(&p))
    };
    w(CAMPAIGN_TOML, campaign.to_toml().as_bytes())?;
    w(SHARD_FILE, b"null")?;
    w(ENCOUNTERS_CSV, &body)?;
    w(CHUNKS_FILE, chunks.as_bytes())?;
    Ok(())
}

/// Why shards could not be merged.
#[derive(Debug, Error)]
pub enum MergeError {
    /// A shard directory could not be read or verified.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The shards do not make one campaign.
    #[error("{0}")]
    Mismatch(String),
}

/// Reads the shard directories `dirs` (written by [`run`] with
/// [`RunOptions::shard`]), verifies each as a resume would (campaign file,
/// checksums, strict rows), checks that they are shards of one campaign that
/// cover every encounter exactly once, and returns the campaign and every
/// row in index order: exactly what one unsharded run gives.
pub fn merge_shards(dirs: &[PathBuf]) -> Result<(Campaign, Vec<Row>), MergeError> {
    let mut campaign: Option<(Campaign, String)> = None;
    let mut parts: Vec<(Shard, Vec<Row>)> = Vec::new();
    for dir in dirs {
        let toml_path = dir.join(CAMPAIGN_TOML);
        let text = std::fs::read_to_string(&toml_path).map_err(|e| RunError::Io {
            path: toml_path.clone(),
            source: e,
        })?;
        let c = Campaign::from_toml(&text)
            .map_err(|e| MergeError::Mismatch(format!("{}: {e}", toml_path.display())))?;
        match &campaign {
            None => campaign = Some((c.clone(), text.clone())),
            Some((_, t)) if *t == text => {}
            Some(_) => {
                return Err(MergeError::Mismatch(format!(
                    "{} is a shard of another campaign (campaign.toml differs)",
                    dir.display()
                )))
            }
        }
        let shard_path = dir.join(SHARD_FILE);
        let shard: Option<Shard> = std::fs::read_to_string(&shard_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .flatten();
        let Some(shard) = shard else {
            return Err(MergeError::Mismatch(format!(
                "{}: not a shard (no shard.json)",
                dir.display()
            )));
        };
        let total = c.encounters + recorded_encounters(&c)?.len() as u64;
        let (first, last) = shard.range(total);
        let methods = c.method_list();
        let (rows, _) = read_existing(
            &dir.join(ENCOUNTERS_CSV),
            &dir.join(CHUNKS_FILE),
            &methods,
            first,
        )?;
        if first + rows.len() as u64 != last {
            return Err(MergeError::Mismatch(format!(
                "{}: shard {}/{} holds {} of its {} encounters: finish it with --resume first",
                dir.display(),
                shard.index,
                shard.count,
                rows.len(),
                last - first
            )));
        }
        parts.push((shard, rows));
    }
    let Some((campaign, _)) = campaign else {
        return Err(MergeError::Mismatch("no shard directory given".into()));
    };
    parts.sort_by_key(|(s, _)| s.index);
    let count = parts.first().map_or(0, |(s, _)| s.count);
    let indices: Vec<u64> = parts.iter().map(|(s, _)| s.index).collect();
    if parts.iter().any(|(s, _)| s.count != count) || indices != (0..count).collect::<Vec<_>>() {
        return Err(MergeError::Mismatch(format!(
            "the shards must be 0/K .. K-1/K of one split, each once; found {:?} of {count}",
            indices
        )));
    }
    Ok((campaign, parts.into_iter().flat_map(|(_, r)| r).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Any f64 bit pattern: subnormals, −0, the largest and smallest.
    fn any_bits() -> impl Strategy<Value = f64> {
        any::<u64>().prop_map(f64::from_bits)
    }

    fn outcome() -> impl Strategy<Value = Outcome> {
        (
            (any_bits(), any_bits(), any_bits(), any_bits(), any_bits()),
            any::<(bool, bool, bool)>(),
        )
            .prop_map(|((d, t, f, m, k), (hit, violation, alert))| Outcome {
                min_separation: d,
                t_min_separation: t,
                hit,
                violation,
                alert,
                deflection_deg: f,
                max_deflection_deg: m,
                ke_change: k,
            })
    }

    /// A row of `methods` outcomes.
    fn row(methods: usize) -> impl Strategy<Value = Row> {
        (
            any::<u64>(),
            prop::array::uniform9(any_bits()),
            any::<bool>(),
            prop::collection::vec(outcome(), methods),
        )
            .prop_map(|(index, g, manoeuvre, outcomes)| Row {
                index,
                weight: g[0],
                miss_distance: g[1],
                horizontal_miss: g[2],
                vertical_miss: g[3],
                relative_heading_deg: g[4],
                approach_bearing_deg: g[5],
                approach_elevation_deg: g[6],
                time_to_cpa: g[7],
                relative_speed: g[8],
                manoeuvre,
                outcomes,
            })
    }

    proptest! {
        /// A chunk's lines, written field by field from one buffer, are the
        /// bytes the `csv` crate writes for the rows' fields as records (as
        /// chunks were written before).
        #[test]
        fn a_rows_line_is_what_the_csv_crate_writes_of_its_fields(
            rows in (0..4usize).prop_flat_map(|m| prop::collection::vec(row(m), 0..5))
        ) {
            let mut want = Vec::new();
            {
                let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(&mut want);
                for r in &rows {
                    w.write_record(r.fields()).unwrap();
                }
                w.flush().unwrap();
            }
            let path = Path::new("encounters.csv");
            prop_assert_eq!(&chunk_text(&rows, path).unwrap(), &want);
        }
    }
}
