//! The `mpi` feature: `mpirun -n R terrane ensemble … --mpi` writes the
//! same files, byte for byte, as the serial run, for 2 and 3 ranks (3
//! does not divide the realisations evenly). Needs `mpirun` (Debian's
//! openmpi-bin: scripts/setup-mpi); `.ci/run` runs it.
#![cfg(feature = "mpi")]

#[path = "support/cli.rs"]
mod cli;

use std::path::Path;
use std::process::Command;

fn ensemble_args<'a>(project: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "-q",
        "ensemble",
        project,
        "-n",
        "7",
        "--seed",
        "11",
        "--cells",
        "6,5,8",
        "--stations",
        "grid:4,3",
        "-o",
        out,
    ]
}

#[test]
fn mpirun_writes_the_serial_files_byte_for_byte() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    for project in ["ensemble/project.toml", "project.toml"] {
        let project = root.join(project);
        let p = project.to_str().unwrap();
        let serial = cli::scratch("ensemble_mpi", "serial");
        let o = cli::terrane(&ensemble_args(p, serial.to_str().unwrap()));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let want = cli::dir_files(&serial);
        assert!(want.iter().any(|(n, _)| n == "gravity.csv"));
        for ranks in ["2", "3"] {
            let out = cli::scratch("ensemble_mpi", &format!("ranks-{ranks}"));
            let mut args = ensemble_args(p, out.to_str().unwrap());
            args.push("--mpi");
            // Container-safe OpenMPI: as root, no ssh agent, no shared
            // memory single copy (ptrace is usually not allowed).
            let o = Command::new("mpirun")
                .args(["-n", ranks, "--oversubscribe"])
                .arg(env!("CARGO_BIN_EXE_terrane"))
                .args(&args)
                .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
                .env("OMPI_MCA_plm_rsh_agent", "")
                .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
                .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
                .output()
                .expect("mpirun (scripts/setup-mpi installs it)");
            assert!(
                o.status.success(),
                "{ranks} ranks: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let got = cli::dir_files(&out);
            let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
            assert_eq!(names(&got), names(&want), "{ranks} ranks");
            for ((n, a), (_, b)) in got.iter().zip(&want) {
                assert!(
                    a == b,
                    "{}: {n} differs from the serial run ({ranks} ranks)",
                    project.display()
                );
            }
            std::fs::remove_dir_all(&out).unwrap();
        }
        std::fs::remove_dir_all(&serial).unwrap();
    }
}
