//! Network namespaces made by a test, so that the coordinator and its workers run as hosts with
//! addresses (and names) of their own instead of sharing 127.0.0.1 (issue #27 item 8).
//!
//! [`Net::create`] makes one namespace per host, each with one end of a veth pair (`eth0`,
//! `10.77.K.i`), the other end plugged into a bridge in the test's own namespace, which holds
//! `10.77.K.254`: one switched /24 that the test process reaches directly. Every host has the
//! name `<role>.<id>.ascent.test`, mapped to its address in `/etc/netns/<ns>/hosts`, which
//! `ip netns exec` mounts over `/etc/hosts` for the processes it starts. [`Net::link_down`]
//! unplugs a host's cable at the switch (`ip link set <bridge port> down`).
//!
//! Names are unique per process and per net (the pid in 6 hex digits and a counter), and so is
//! the subnet K (the first one no address of this namespace uses). Everything is removed on
//! drop, also when the test panics; leftovers of a test process that was killed (its pid gone)
//! are removed by the next [`Net::create`].
//!
//! Needs root and iproute2. Where a net cannot be made, [`Net::create`] says why, and
//! [`net_or_skip`] prints `SKIPPED: ...` to the test's stderr (not captured by the test
//! harness) and returns `None`; with `ASCENT_REQUIRE_NETNS=1` it panics instead.

use crate::{bin, command, Proc};
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

/// One host of a [`Net`].
#[derive(Debug, Clone)]
pub struct Host {
    /// Network namespace (`ip netns` name).
    pub ns: String,
    /// IPv4 address in the net, e.g. `10.77.9.1`.
    pub ip: String,
    /// DNS name, `<role>.<id>.ascent.test`, resolvable inside every host of the net.
    pub name: String,
    /// The bridge port (host end of the veth pair) in the test's namespace.
    pub port: String,
}

/// Namespaces connected by a bridge; removed on drop.
pub struct Net {
    /// Unique tag of this net (pid and counter, hex).
    pub id: String,
    pub hosts: Vec<Host>,
    /// Address of the test process on the bridge (`10.77.K.254`).
    pub gateway: String,
    bridge: String,
    bridge_made: bool,
    namespaces: Vec<String>,
    /// Whether this net made `/etc/netns` (then it removes it again, if empty).
    etc_netns_made: bool,
}

/// Prefixes of everything a [`Net`] creates (stale-leftover sweep).
const NS_PREFIX: &str = "ascent-e2e-";
const LINK_PREFIXES: [&str; 3] = ["asb", "asv", "asn"];

fn run(cmd: &mut Command) -> Result<Output, String> {
    cmd.stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run {cmd:?}: {e}"))
}

/// `ip args..`; an error holds the command and its stderr.
pub fn ip(args: &[&str]) -> Result<String, String> {
    let out = run(Command::new("ip").args(args))?;
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    } else {
        Err(format!(
            "`ip {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Effective uid of this process (from /proc/self/status).
fn euid() -> Option<u32> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("Uid:"))?;
    line.split_whitespace().nth(2)?.parse().ok()
}

fn pid_alive(pid: u32) -> bool {
    std::path::Path::new(&format!("/proc/{pid}")).exists()
}

fn hosts_dir(ns: &str) -> PathBuf {
    PathBuf::from("/etc/netns").join(ns)
}

/// Why this process cannot make network namespaces, if it cannot (checked before trying).
pub fn unavailable() -> Option<String> {
    if !cfg!(target_os = "linux") {
        return Some("network namespaces are Linux-only".into());
    }
    match euid() {
        Some(0) => {}
        Some(u) => return Some(format!("the test runs as uid {u}, not root")),
        None => return Some("the uid is unknown (/proc/self/status unreadable)".into()),
    }
    if let Err(e) = ip(&["-V"]) {
        return Some(format!("iproute2 is not usable: {e}"));
    }
    None
}

/// Removes what a killed test process left behind (namespaces and links whose pid is gone).
fn sweep_stale() {
    let stale_pid = |hex: &str| {
        u32::from_str_radix(hex, 16)
            .ok()
            .filter(|p| *p != std::process::id() && !pid_alive(*p))
    };
    if let Ok(list) = ip(&["netns", "list"]) {
        for ns in list.lines().filter_map(|l| l.split_whitespace().next()) {
            if let Some(rest) = ns.strip_prefix(NS_PREFIX) {
                if rest.get(..6).and_then(stale_pid).is_some() {
                    let _ = ip(&["netns", "del", ns]);
                    let _ = std::fs::remove_dir_all(hosts_dir(ns));
                }
            }
        }
    }
    if let Ok(list) = ip(&["-o", "link", "show"]) {
        for l in list.lines() {
            let Some(name) = l.split(": ").nth(1) else {
                continue;
            };
            let name = name.split('@').next().unwrap_or(name);
            if LINK_PREFIXES.iter().any(|p| name.starts_with(p))
                && name.len() >= 9
                && name.get(3..9).and_then(stale_pid).is_some()
            {
                let _ = ip(&["link", "del", name]);
            }
        }
    }
}

impl Net {
    /// Makes one namespace per role (`roles[i]` gets `10.77.K.(i + 1)`), or says why it cannot.
    pub fn create(roles: &[&str]) -> Result<Net, String> {
        if let Some(why) = unavailable() {
            return Err(why);
        }
        assert!(roles.len() <= 9, "at most 9 hosts per net");
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed) % 16;
        let id = format!("{:06x}{n:x}", std::process::id() & 0xff_ffff);
        sweep_stale();
        let used = ip(&["-o", "-4", "addr", "show"])?;
        let start = (std::process::id() as usize * 7 + n * 13) % 250;
        let k = (0..250)
            .map(|j| (start + j) % 250 + 1)
            .find(|k| !used.contains(&format!("10.77.{k}.")))
            .ok_or("every subnet 10.77.1-250.0/24 is in use")?;
        let mut net = Net {
            gateway: format!("10.77.{k}.254"),
            bridge: format!("asb{id}"),
            bridge_made: false,
            namespaces: Vec::new(),
            etc_netns_made: !std::path::Path::new("/etc/netns").exists(),
            hosts: Vec::new(),
            id,
        };
        net.build(roles, k)?;
        Ok(net)
    }

    fn build(&mut self, roles: &[&str], k: usize) -> Result<(), String> {
        let br = self.bridge.clone();
        ip(&["link", "add", &br, "type", "bridge"])?;
        self.bridge_made = true;
        ip(&["addr", "add", &format!("{}/24", self.gateway), "dev", &br])?;
        ip(&["link", "set", &br, "up"])?;
        for (i, role) in roles.iter().enumerate() {
            let ns = format!("{NS_PREFIX}{}-{role}", self.id);
            ip(&["netns", "add", &ns])?;
            self.namespaces.push(ns.clone());
            let port = format!("asv{}{i}", self.id);
            let peer = format!("asn{}{i}", self.id);
            ip(&["link", "add", &port, "type", "veth", "peer", "name", &peer])?;
            ip(&["link", "set", &peer, "netns", &ns])?;
            ip(&["-n", &ns, "link", "set", &peer, "name", "eth0"])?;
            let addr = format!("10.77.{k}.{}", i + 1);
            ip(&[
                "-n",
                &ns,
                "addr",
                "add",
                &format!("{addr}/24"),
                "dev",
                "eth0",
            ])?;
            ip(&["-n", &ns, "link", "set", "eth0", "up"])?;
            ip(&["-n", &ns, "link", "set", "lo", "up"])?;
            ip(&["link", "set", &port, "master", &br, "up"])?;
            self.hosts.push(Host {
                ns,
                ip: addr,
                name: format!("{role}.{}.ascent.test", self.id),
                port,
            });
        }
        let mut hosts = String::from("127.0.0.1 localhost\n::1 localhost\n");
        for h in &self.hosts {
            hosts += &format!("{} {}\n", h.ip, h.name);
        }
        for h in &self.hosts {
            let d = hosts_dir(&h.ns);
            std::fs::create_dir_all(&d)
                .and_then(|_| std::fs::write(d.join("hosts"), &hosts))
                .map_err(|e| format!("{}: {e}", d.display()))?;
        }
        Ok(())
    }

    /// Unplugs host `i` from the switch: its bridge port goes down (its own `eth0` loses the
    /// carrier; packets to and from it are lost, connections are not reset).
    pub fn link_down(&self, i: usize) -> Result<(), String> {
        ip(&["link", "set", &self.hosts[i].port, "down"]).map(|_| ())
    }

    /// Plugs host `i` in again.
    pub fn link_up(&self, i: usize) -> Result<(), String> {
        ip(&["link", "set", &self.hosts[i].port, "up"]).map(|_| ())
    }

    /// `ip netns exec <host i's namespace> <binary name>` with `RUST_LOG=log`, without this
    /// process's token variables, then `envs` (as [`command`]). `ip` execs the binary, so the
    /// child's pid is the binary's.
    pub fn command(&self, i: usize, name: &str, log: &str, envs: &[(&str, &str)]) -> Command {
        let inner = command(name, log, envs);
        let mut cmd = Command::new("ip");
        cmd.args(["netns", "exec", &self.hosts[i].ns])
            .arg(bin(name));
        for (k, v) in inner.get_envs() {
            match v {
                Some(v) => cmd.env(k, v),
                None => cmd.env_remove(k),
            };
        }
        cmd
    }

    /// [`Proc::spawn_with`] inside host `i`.
    pub fn spawn(
        &self,
        i: usize,
        name: &str,
        args: &[String],
        envs: &[(&str, &str)],
        lines: usize,
    ) -> (Proc, Vec<String>) {
        let log = std::env::var("RUST_LOG").unwrap_or_else(|_| "warn".into());
        Proc::spawn_cmd(self.command(i, name, &log, envs), name, args, lines)
    }
}

impl Drop for Net {
    fn drop(&mut self) {
        for ns in &self.namespaces {
            // Processes a test left inside (normally killed by their Proc handles first).
            if let Ok(pids) = ip(&["netns", "pids", ns]) {
                for pid in pids.split_whitespace() {
                    let _ = Command::new("kill").args(["-KILL", pid]).status();
                }
            }
            let _ = ip(&["netns", "del", ns]);
            let _ = std::fs::remove_dir_all(hosts_dir(ns));
        }
        // Deleting a namespace deletes its veth ends, and with them the bridge ports.
        if self.bridge_made {
            let _ = ip(&["link", "del", &self.bridge]);
        }
        if self.etc_netns_made {
            let _ = std::fs::remove_dir("/etc/netns");
        }
    }
}

/// [`Net::create`], or `None` after printing `SKIPPED: <test>: ... because <reason>` to stderr
/// (written to the file descriptor, so it shows without `--nocapture`). With
/// `ASCENT_REQUIRE_NETNS=1` (a CI that must run these tests) it panics instead of skipping.
pub fn net_or_skip(test: &str, roles: &[&str]) -> Option<Net> {
    match Net::create(roles) {
        Ok(n) => Some(n),
        Err(why) => {
            if std::env::var("ASCENT_REQUIRE_NETNS").is_ok_and(|v| v == "1") {
                panic!("{test}: network namespaces are required (ASCENT_REQUIRE_NETNS=1): {why}");
            }
            let _ = writeln!(
                std::io::stderr().lock(),
                "SKIPPED: {test}: the network-namespace test did not run because {why}"
            );
            None
        }
    }
}
