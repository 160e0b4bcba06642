//! Benchmark kernel of `raildyn-io` (issue 12): reading an hour of wheel–rail force channels.
//!
//! `io/read-channels-1h`: a CSV of one hour at 1 kHz — `time` and `Y_1L,Q_1L … Y_4R,Q_4R`, 17
//! columns × 3.6 M rows = 61.2 M cells, forces written with two decimals in N as a logger
//! writes them (about 0.55 GB) — read from the page cache into columns by
//! `NumericTable::from_path`, the path `raildyn criteria` and `raildyn filter` take. The
//! throughput is the file's size over the median time; the issue asks ≥ 100 MB/s.

use super::Kernel;
use anyhow::{Context, Result};
use raildyn::io::NumericTable;
use std::hint::black_box;
use std::io::Write as _;
use std::path::PathBuf;

/// Rows: one hour at 1 kHz.
const ROWS: usize = 3_600_000;
/// Wheels: four wheelsets.
const WHEELS: [&str; 8] = ["1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"];

/// The benchmark's file, removed when the kernel is dropped.
struct TempFile(PathBuf);

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Write the channel file: deterministic signals (a 1.3 Hz sway, a 45 Hz component and
/// xorshift noise) around Q0 = 60 kN and Y = 0.2·Q.
fn write_channels(path: &PathBuf) -> Result<u64> {
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
    let mut header = String::from("time");
    for w in WHEELS {
        header += &format!(",Y_{w},Q_{w}");
    }
    writeln!(out, "{header}")?;
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        #[allow(clippy::cast_precision_loss)]
        let unit = (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
        unit
    };
    let mut line = String::with_capacity(256);
    for i in 0..ROWS {
        #[allow(clippy::cast_precision_loss)]
        let t = i as f64 / 1000.0;
        line.clear();
        line += &format!("{t:.3}");
        for (k, _) in WHEELS.iter().enumerate() {
            #[allow(clippy::cast_precision_loss)]
            let phase = k as f64;
            let q = 60e3
                + 5e3 * (2.0 * std::f64::consts::PI * 1.3 * t + phase).sin()
                + 2e3 * (2.0 * std::f64::consts::PI * 45.0 * t).sin()
                + 3e3 * noise();
            let y = 0.2 * q + 5e3 * noise();
            line += &format!(",{y:.2},{q:.2}");
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    out.flush()?;
    Ok(std::fs::metadata(path)?.len())
}

pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let path = std::env::temp_dir().join(format!(
        "raildyn-bench-channels-1h-{}.csv",
        std::process::id()
    ));
    let file = TempFile(path);
    let bytes = write_channels(&file.0)?;
    // Check once that the file reads whole.
    let table = NumericTable::from_path(&file.0)?;
    anyhow::ensure!(
        table.rows() == ROWS && table.names().len() == 1 + 2 * WHEELS.len(),
        "the channel file read back as {} rows × {} columns",
        table.rows(),
        table.names().len()
    );
    drop(table);
    Ok(vec![Kernel {
        name: "io/read-channels-1h",
        bytes: Some(bytes),
        run: Box::new(move || {
            black_box(NumericTable::from_path(black_box(&file.0)).ok());
        }),
    }])
}
