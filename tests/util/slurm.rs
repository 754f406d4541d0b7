//! A Slurm cluster on this machine for the Slurm executor's tests: munged,
//! slurmctld and slurmd from the Debian packages `munge` and `slurm-wlm`
//! (`.ci/run` installs them), one node of 2 CPUs on 127.0.0.1, configured
//! in a folder of its own (`SLURM_CONF`, so the machine's own Slurm
//! configuration, if any, is left alone) and started as root. A cluster
//! that this set-up started earlier and still answers is used again. Where
//! Slurm cannot start, the set-up panics: the tests fail, they never skip.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Where the cluster's configuration, state and logs live.
const DIR: &str = "/tmp/ballast-slurm";

pub struct Cluster {
    /// The slurm.conf every Slurm command of the tests reads (`SLURM_CONF`).
    pub conf: PathBuf,
}

impl Cluster {
    /// A command with this cluster's configuration in its environment.
    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut command = Command::new(program);
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// The jobs of the cluster's queue (`squeue`), one line each.
    pub fn queue(&self) -> Vec<String> {
        let output = self.command("squeue").args(["-h", "-r", "-o", "%i %T"]).output().expect("squeue runs");
        String::from_utf8_lossy(&output.stdout).lines().map(String::from).collect()
    }
}

fn run(command: &mut Command) -> Result<String, String> {
    let output = command.output().map_err(|e| format!("{command:?}: {e}"))?;
    let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    if output.status.success() { Ok(text) } else { Err(format!("{command:?} failed: {text}")) }
}

fn tail(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}

/// The cluster, started on first use.
pub fn cluster() -> &'static Cluster {
    static CLUSTER: OnceLock<Cluster> = OnceLock::new();
    CLUSTER.get_or_init(|| start().unwrap_or_else(|e| panic!("the test Slurm cluster cannot start: {e}")))
}

fn start() -> Result<Cluster, String> {
    for tool in ["munged", "munge", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo"] {
        if which(tool).is_none() {
            return Err(format!("'{tool}' is not installed: apt-get install slurm-wlm munge (.ci/run does this)"));
        }
    }
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("the set-up starts munged, slurmctld and slurmd as root: run the tests as root".into());
    }
    let dir = PathBuf::from(DIR);
    for sub in ["state", "spool", "log"] {
        std::fs::create_dir_all(dir.join(sub)).map_err(|e| format!("creating {DIR}/{sub}: {e}"))?;
    }
    let host = run(Command::new("hostname").arg("-s"))?.trim().to_string();
    let conf = dir.join("slurm.conf");
    let text = format!(
        "# The ballast tests' one-node cluster (tests/util/slurm.rs).\n\
         ClusterName=ballasttest\nSlurmctldHost={host}(127.0.0.1)\nSlurmUser=root\nSlurmdUser=root\n\
         AuthType=auth/munge\nStateSaveLocation={DIR}/state\nSlurmdSpoolDir={DIR}/spool\n\
         ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n\
         SelectTypeParameters=CR_CPU\nSchedulerType=sched/backfill\nReturnToService=2\n\
         # Ended tasks stay visible to scontrol (no accounting database here).\nMinJobAge=3600\n\
         KillWait=5\nSlurmctldPidFile={DIR}/slurmctld.pid\nSlurmdPidFile={DIR}/slurmd.pid\n\
         SlurmctldLogFile={DIR}/log/slurmctld.log\nSlurmdLogFile={DIR}/log/slurmd.log\n\
         JobCompType=jobcomp/none\nAccountingStorageType=accounting_storage/none\n\
         JobAcctGatherType=jobacct_gather/none\nMpiDefault=none\nSlurmctldPort=6817\nSlurmdPort=6818\n\
         NodeName={host} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n\
         PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP\n"
    );
    if std::fs::read_to_string(&conf).ok().as_deref() != Some(text.as_str()) {
        std::fs::write(&conf, &text).map_err(|e| format!("writing {}: {e}", conf.display()))?;
    }
    start_munge()?;
    let cluster = Cluster { conf };
    if node_ready(&cluster) {
        return Ok(cluster);
    }
    for daemon in ["slurmd", "slurmctld"] {
        // Only daemons this set-up started (their pid files are ours).
        if let Ok(pid) = std::fs::read_to_string(dir.join(format!("{daemon}.pid")))
            && let Ok(pid) = pid.trim().parse::<i32>()
        {
            // SAFETY: signalling a process by its id.
            unsafe { libc::kill(pid, libc::SIGTERM) };
        }
    }
    std::thread::sleep(Duration::from_secs(1));
    let daemon = |name: &str| which(name).unwrap_or_else(|| PathBuf::from(name));
    run(cluster.command(daemon("slurmctld")).arg("-c"))
        .map_err(|e| format!("{e}\n{}", tail(&dir.join("log/slurmctld.log"))))?;
    run(cluster.command(daemon("slurmd")).args(["-N", &host]))
        .map_err(|e| format!("{e}\n{}", tail(&dir.join("log/slurmd.log"))))?;
    let start = Instant::now();
    while !node_ready(&cluster) {
        if start.elapsed() > Duration::from_secs(60) {
            return Err(format!(
                "the node is not idle after 60 s (sinfo: {:?})\nslurmctld.log:\n{}\nslurmd.log:\n{}",
                run(cluster.command("sinfo").args(["-h", "-N", "-o", "%T"])),
                tail(&dir.join("log/slurmctld.log")),
                tail(&dir.join("log/slurmd.log"))
            ));
        }
        let _ = run(cluster.command("scontrol").args(["update", &format!("nodename={host}"), "state=resume"]));
        std::thread::sleep(Duration::from_millis(500));
    }
    Ok(cluster)
}

/// Whether the node takes jobs.
fn node_ready(cluster: &Cluster) -> bool {
    run(cluster.command("sinfo").args(["-h", "-N", "-o", "%T"]))
        .is_ok_and(|s| ["idle", "mixed", "allocated"].iter().any(|state| s.trim().starts_with(state)))
}

fn start_munge() -> Result<(), String> {
    let works = || run(Command::new("sh").args(["-c", "munge -n | unmunge"])).is_ok();
    if works() {
        return Ok(());
    }
    let key = Path::new("/etc/munge/munge.key");
    if !key.exists() {
        run(Command::new("sh").args([
            "-c",
            "mkdir -p /etc/munge && dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 2>/dev/null \
             && chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key",
        ]))?;
    }
    run(Command::new("sh").args([
        "-c",
        "mkdir -p /run/munge /var/lib/munge /var/log/munge && chown munge:munge /run/munge /var/lib/munge /var/log/munge",
    ]))?;
    let munged = which("munged").unwrap_or_else(|| PathBuf::from("munged"));
    run(Command::new("su").args(["-s", "/bin/sh", "munge", "-c"]).arg(&munged))?;
    let start = Instant::now();
    while !works() {
        if start.elapsed() > Duration::from_secs(20) {
            return Err(format!("munged does not answer: {}", tail(Path::new("/var/log/munge/munged.log"))));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    Ok(())
}

fn which(tool: &str) -> Option<PathBuf> {
    let paths = std::env::var_os("PATH")?;
    std::env::split_paths(&paths)
        .chain(["/usr/sbin", "/sbin"].map(PathBuf::from))
        .map(|p| p.join(tool))
        .find(|p| p.is_file())
}
