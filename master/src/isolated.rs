//! A unit in a process of its own: the FMU's library is loaded by a child `drillsim unit-host`,
//! which the master drives over a pipe with a watchdog on every call, so a unit that crashes,
//! aborts, exits or hangs ends the run with an error naming the unit, the call and the time
//! (and its temporary folder removed by this process), never by taking the master down. The
//! same shape as libcosim's proxyfmu and fmpy's remoting: the importer keeps the unpacked FMU
//! and the variable table, the child only makes the C calls.
//!
//! The child is the running executable itself (`std::env::current_exe()`) started as
//! `<exe> unit-host DIR BINARY GUID NAME`: a program that isolates units must hand that
//! command to [`host`] (drillsim's `main` does, as a hidden subcommand).
//!
//! Which FMUs are isolated ([`Mode`]): by default those this machine's drillsim did not build.
//! The exporter records the SHA-256 of every library it packs ([`remember_own`]); an FMU whose
//! library is one of them runs in this process, at full speed; any other in its own.
//!
//! The protocol is framed little-endian binary over the child's stdin and a copy of its stdout
//! (the child points its own stdout at stderr before loading the library, so a unit that prints
//! cannot corrupt it). Every call is answered, but sets and steps are not waited for: their
//! replies are read with the next get, so one `fmi2DoStep` with its exchange of outputs costs
//! one round trip (measured in the README's "Reliability"). The watchdog is `poll(2)` on the
//! reply pipe; on hosts without it (Windows) the master waits for a hung unit without limit.

use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use super::archive::Unpacked;
use super::fmu::{self, FmuSlave};
use super::slave::{Slave, VarInfo};
use crate::error::Error;

/// Which units run in a process of their own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Mode {
    /// Those whose library this machine's drillsim did not build (the default).
    #[default]
    Foreign,
    /// Every unit.
    Always,
    /// None: every library is loaded into this process.
    Never,
}

/// How units are loaded: where, and how long one FMI call of an isolated unit may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isolation {
    pub mode: Mode,
    /// Seconds one call (fmi2Instantiate included) may take before the unit is stopped.
    pub call_timeout: f64,
}

impl Default for Isolation {
    fn default() -> Self {
        Isolation {
            mode: Mode::Foreign,
            call_timeout: DEFAULT_CALL_TIMEOUT,
        }
    }
}

/// Long enough for the slowest honest call (drillsim's BHA's fmi2Instantiate, which builds its
/// mesh: measured in master/README.md), short enough that a hung unit is reported while someone
/// watches.
pub const DEFAULT_CALL_TIMEOUT: f64 = 60.0;

impl Isolation {
    /// Every unit in this process (`--isolate never`), at the default timeout.
    pub fn never() -> Self {
        Isolation {
            mode: Mode::Never,
            ..Isolation::default()
        }
    }
    /// A positive, finite timeout.
    pub fn check(&self) -> Result<(), Error> {
        if self.call_timeout.is_finite() && self.call_timeout > 0.0 {
            Ok(())
        } else {
            Err(Error::options(format!(
                "--unit-timeout {}: must be a positive number of seconds",
                self.call_timeout
            )))
        }
    }
}

/// Load `fmu` as `name`, in this process or in its own as `isolation` says.
pub fn load(fmu: &Path, name: &str, isolation: Isolation) -> Result<Box<dyn Slave>, Error> {
    isolation.check()?;
    let unit = fmu::open(fmu)?;
    let own = match isolation.mode {
        Mode::Never => true,
        Mode::Always => false,
        Mode::Foreign => is_own(&unit.dir.0.join(&unit.binary)),
    };
    let guid = unit.description.guid.clone();
    let dir = unit.dir.0.clone();
    if own {
        let slave =
            FmuSlave::instantiate(&dir, &unit.binary, &guid, unit.vars, name, Some(unit.dir))
                .map_err(|e| e.in_file(fmu))?;
        Ok(Box::new(slave))
    } else {
        let timeout = Duration::from_secs_f64(isolation.call_timeout);
        let slave = Isolated::start(unit.dir, &unit.binary, &guid, unit.vars, name, timeout)
            .map_err(|e| e.in_file(fmu))?;
        Ok(Box::new(slave))
    }
}

// ---- what this machine built -------------------------------------------------------------

/// The file of SHA-256 digests of the libraries this machine's drillsim packed into FMUs.
fn own_list() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("LOCALAPPDATA").map(PathBuf::from))
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("drillsim").join("own-libraries.sha256"))
}

fn digest(path: &Path) -> Option<String> {
    use sha2::Digest;
    let mut file = std::fs::File::open(path).ok()?;
    let mut hasher = sha2::Sha256::new();
    std::io::copy(&mut file, &mut hasher).ok()?;
    Some(format!("{:x}", hasher.finalize()))
}

/// Record `library` (a binary the exporter packs) as this machine's own. A failure only means
/// its FMUs will run isolated, so it is reported, not fatal.
pub fn remember_own(library: &Path) {
    let (Some(list), Some(digest)) = (own_list(), digest(library)) else {
        return;
    };
    let known = std::fs::read_to_string(&list).unwrap_or_default();
    if known.lines().any(|l| l == digest) {
        return;
    }
    let written = std::fs::create_dir_all(list.parent().unwrap_or(Path::new(".")))
        .and_then(|()| {
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&list)
        })
        .and_then(|mut f| writeln!(f, "{digest}"));
    if let Err(e) = written {
        eprintln!(
            "drillsim: cannot record {} as built here in {} ({e}): its FMUs will run in a process of their own",
            library.display(),
            list.display()
        );
    }
}

fn is_own(library: &Path) -> bool {
    let (Some(list), Some(digest)) = (own_list(), digest(library)) else {
        return false;
    };
    std::fs::read_to_string(list).is_ok_and(|known| known.lines().any(|l| l == digest))
}

// ---- the protocol ----------------------------------------------------------------------------

const ENTER_INITIALIZATION: u8 = 1;
const EXIT_INITIALIZATION: u8 = 2;
const SET_REAL: u8 = 3;
const SET_INTEGER: u8 = 4;
const SET_BOOLEAN: u8 = 5;
const GET_REAL: u8 = 6;
const DO_STEP: u8 = 7;

const REPLY_OK: u8 = 0;
const REPLY_ERROR: u8 = 1;

/// A reply, as the reader thread hands it over.
enum Reply {
    Ok(Vec<f64>),
    Error(String),
}

/// A call sent to the child: the FMI function, and the step of an `fmi2DoStep`.
struct Pending {
    call: &'static str,
    step: Option<(f64, f64)>,
}

impl Pending {
    fn of(call: &'static str) -> Pending {
        Pending { call, step: None }
    }

    /// The call as errors name it: `fmi2DoStep(t = 0.2, h = 0.001)`, `fmi2GetReal`.
    fn label(&self) -> String {
        match self.step {
            Some((time, h)) => format!("{}(t = {time}, h = {h})", self.call),
            None => self.call.to_string(),
        }
    }
}

fn put_u32(out: &mut impl Write, v: u32) -> std::io::Result<()> {
    out.write_all(&v.to_le_bytes())
}
fn put_f64(out: &mut impl Write, v: f64) -> std::io::Result<()> {
    out.write_all(&v.to_le_bytes())
}
fn take<const N: usize>(from: &mut impl Read) -> std::io::Result<[u8; N]> {
    let mut b = [0u8; N];
    from.read_exact(&mut b)?;
    Ok(b)
}
fn get_u32(from: &mut impl Read) -> std::io::Result<u32> {
    take::<4>(from).map(u32::from_le_bytes)
}
fn get_f64(from: &mut impl Read) -> std::io::Result<f64> {
    take::<8>(from).map(f64::from_le_bytes)
}
/// A count from the other side, bounded so a corrupt frame cannot make it allocate without end.
fn get_count(from: &mut impl Read) -> std::io::Result<usize> {
    let n = get_u32(from)? as usize;
    if n > 1 << 24 {
        return Err(std::io::Error::other(format!(
            "frame count {n} is implausible"
        )));
    }
    Ok(n)
}

fn read_reply(from: &mut impl Read) -> std::io::Result<Reply> {
    match take::<1>(from)?[0] {
        REPLY_OK => {
            let n = get_count(from)?;
            (0..n)
                .map(|_| get_f64(from))
                .collect::<Result<_, _>>()
                .map(Reply::Ok)
        }
        REPLY_ERROR => {
            let n = get_count(from)?;
            let mut text = vec![0u8; n];
            from.read_exact(&mut text)?;
            Ok(Reply::Error(String::from_utf8_lossy(&text).into_owned()))
        }
        other => Err(std::io::Error::other(format!("unknown reply tag {other}"))),
    }
}

// ---- the master's side -----------------------------------------------------------------------

/// A unit running in a `drillsim unit-host` child.
pub struct Isolated {
    name: String,
    vars: Vec<VarInfo>,
    child: Child,
    /// `None` once closed (Drop).
    to_child: Option<BufWriter<ChildStdin>>,
    from_child: BufReader<Watched>,
    timeout: Duration,
    /// Outputs read since the unit last changed (a set, a step): value by value reference.
    /// A get the cache holds is answered here (FMI 2.0 getters have no side effects).
    cache: std::collections::HashMap<u32, f64>,
    /// Every value reference the master has read: fetched together with any get that goes
    /// to the child, so the master's later reads of the same step (recording) cost nothing.
    read: Vec<u32>,
    /// The calls sent whose replies have not been read yet, oldest first.
    outstanding: std::collections::VecDeque<Pending>,
    /// Set once the child is gone: every later call returns it.
    gone: Option<Error>,
    /// Removed after the child has ended (Drop).
    _dir: Unpacked,
}

impl Isolated {
    fn start(
        dir: Unpacked,
        binary: &str,
        guid: &str,
        vars: Vec<VarInfo>,
        name: &str,
        timeout: Duration,
    ) -> Result<Self, Error> {
        let exe = std::env::current_exe().map_err(|e| {
            let message = format!("cannot find the drillsim executable to host the unit: {e}");
            Error::io_without_path(message, e)
        })?;
        let mut child = Command::new(&exe)
            .arg("unit-host")
            .arg(&dir.0)
            .arg(binary)
            .arg(guid)
            .arg(name)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| {
                let message = format!("cannot start a process for the unit: {e}");
                Error::io(&exe, message, e)
            })?;
        let no_pipe =
            |message: &str| Error::io_without_path(message, std::io::ErrorKind::BrokenPipe.into());
        let to_child = Some(BufWriter::new(
            child
                .stdin
                .take()
                .ok_or_else(|| no_pipe("no pipe to the unit"))?,
        ));
        let from_child = BufReader::new(Watched {
            pipe: child
                .stdout
                .take()
                .ok_or_else(|| no_pipe("no pipe from the unit"))?,
            deadline: Instant::now() + timeout,
        });
        let mut unit = Isolated {
            name: name.to_string(),
            vars,
            child,
            to_child,
            from_child,
            timeout,
            cache: Default::default(),
            read: Vec::new(),
            outstanding: [Pending::of("fmi2Instantiate")].into(),
            gone: None,
            _dir: dir,
        };
        // The child's first reply is fmi2Instantiate's.
        unit.answer()?;
        Ok(unit)
    }

    /// Send what is buffered and read the replies of every outstanding call, in order; the
    /// values of the last. The first call that failed is the error; a crash, an exit or the
    /// watchdog (the time one reply may take) become an error naming the unit and the call.
    fn answer(&mut self) -> Result<Vec<f64>, Error> {
        if let Some(gone) = &self.gone {
            return Err(gone.clone());
        }
        let sent = self.to_child.as_mut().map(|pipe| pipe.flush());
        let mut result = Ok(Vec::new());
        while let Some(call) = self.outstanding.pop_front() {
            self.from_child.get_mut().deadline = Instant::now() + self.timeout;
            let reply = match sent {
                Some(Ok(())) => read_reply(&mut self.from_child),
                _ => Err(std::io::ErrorKind::BrokenPipe.into()),
            };
            match reply {
                Ok(Reply::Ok(values)) => {
                    if result.is_ok() {
                        result = Ok(values);
                    }
                }
                Ok(Reply::Error(message)) => {
                    if result.is_ok() {
                        // The child's text, as its FmuSlave made it: the status it names is
                        // not carried apart.
                        result = Err(self.failed(&call, message));
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {
                    let _ = self.child.kill();
                    let _ = self.child.wait();
                    let what = format!(
                        "{} did not return within {} s (the unit hangs); its process was stopped",
                        call.label(),
                        self.timeout.as_secs_f64()
                    );
                    return Err(self.end(&call, what));
                }
                Err(_) => {
                    let how = match self.child.wait() {
                        Ok(status) => ended(status),
                        Err(e) => format!("ended ({e})"),
                    };
                    let what = format!("the unit's process {how} during {}", call.label());
                    return Err(self.end(&call, what));
                }
            }
        }
        result
    }

    /// Queue a call: its frame is sent with the next one that is waited for. Anything but a
    /// get may change the outputs, so the cache goes.
    fn call(
        &mut self,
        pending: Pending,
        frame: impl FnOnce(&mut BufWriter<ChildStdin>) -> std::io::Result<()>,
    ) {
        if pending.call != "fmi2GetReal" {
            self.cache.clear();
        }
        self.outstanding.push_back(pending);
        // A write to a child that is gone fails here; the wait that follows reports why.
        if let Some(pipe) = self.to_child.as_mut() {
            let _ = frame(pipe);
        }
    }

    /// `call` failed, in the words `message`.
    fn failed(&self, call: &Pending, message: String) -> Error {
        Error::Unit {
            unit: self.name.clone(),
            call: call.call.to_string(),
            time: call.step.map(|(time, _)| time),
            status: None,
            reason: None,
            message,
        }
    }

    /// The child is gone during `call` (`what` happened): this error, and every later call's.
    fn end(&mut self, call: &Pending, what: String) -> Error {
        let e = self.failed(call, format!("{}: {what}", self.name));
        self.gone = Some(e.clone());
        e
    }

    fn set<T: Copy>(
        &mut self,
        (op, call): (u8, &'static str),
        vrs: &[u32],
        values: &[T],
        put: fn(&mut BufWriter<ChildStdin>, T) -> std::io::Result<()>,
    ) -> Result<(), Error> {
        if let Some(gone) = &self.gone {
            return Err(gone.clone());
        }
        let n = vrs.len().min(values.len());
        self.call(Pending::of(call), |out| {
            out.write_all(&[op])?;
            put_u32(out, n as u32)?;
            for (vr, v) in vrs.iter().zip(values).take(n) {
                put_u32(out, *vr)?;
                put(out, *v)?;
            }
            Ok(())
        });
        Ok(())
    }
}

/// How long a side of the pipe polls without sleeping before it blocks. A process that sleeps
/// on an otherwise idle machine takes tens of µs to be woken (measured: master/README.md), more
/// than the call it waits for; a reply or the next request mostly comes within this.
const SPIN: Duration = Duration::from_micros(200);

/// Wait until `fd` can be read, at most until `deadline` (`Err(TimedOut)` then): polled
/// without sleeping for [`SPIN`], then `poll(2)` asleep. Elsewhere than unix it returns at once
/// (the read then blocks: there is no watchdog; README "Reliability").
fn wait_readable(
    #[allow(unused)] fd: i32,
    #[allow(unused)] spin: Duration,
    #[allow(unused)] deadline: Option<Instant>,
) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        let spin_until = Instant::now() + spin;
        loop {
            let now = Instant::now();
            let milliseconds = if now < spin_until {
                0
            } else {
                deadline.map_or(-1, |d| {
                    d.saturating_duration_since(now)
                        .as_millis()
                        .min(i32::MAX as u128) as i32
                })
            };
            let mut watched = libc::pollfd {
                fd,
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd for the call.
            match unsafe { libc::poll(&mut watched, 1, milliseconds) } {
                n if n > 0 => return Ok(()),
                0 if milliseconds != 0 => return Err(std::io::ErrorKind::TimedOut.into()),
                0 => std::hint::spin_loop(),
                _ => {
                    let e = std::io::Error::last_os_error();
                    if e.kind() != std::io::ErrorKind::Interrupted {
                        return Err(e);
                    }
                }
            }
        }
    }
    #[cfg(not(unix))]
    Ok(())
}

#[cfg(unix)]
fn raw_fd(of: &impl std::os::fd::AsRawFd) -> i32 {
    of.as_raw_fd()
}
#[cfg(not(unix))]
fn raw_fd<T>(_: &T) -> i32 {
    -1
}

/// The child's replies, each read waiting at most until `deadline` (the watchdog), so no
/// thread stands between the unit and the master.
struct Watched {
    pipe: ChildStdout,
    deadline: Instant,
}

impl Read for Watched {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        wait_readable(raw_fd(&self.pipe), SPIN, Some(self.deadline))?;
        self.pipe.read(buf)
    }
}

/// The master's requests, as the child reads them: awake for [`SPIN`] before it sleeps.
struct Requests(std::io::Stdin);

impl Read for Requests {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        wait_readable(raw_fd(&self.0), Duration::ZERO, None)?;
        self.0.lock().read(buf)
    }
}

/// How a child process ended, in words.
fn ended(status: std::process::ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            let name = match signal {
                4 => "SIGILL",
                6 => "SIGABRT",
                7 => "SIGBUS",
                8 => "SIGFPE",
                9 => "SIGKILL",
                11 => "SIGSEGV",
                15 => "SIGTERM",
                _ => "a signal",
            };
            return format!("crashed ({name}, signal {signal})");
        }
    }
    match status.code() {
        Some(code) => format!("exited (status {code}: the unit's library ended the process)"),
        None => "ended".into(),
    }
}

impl Slave for Isolated {
    fn name(&self) -> &str {
        &self.name
    }
    fn variables(&self) -> &[VarInfo] {
        &self.vars
    }
    fn enter_initialization(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        self.call(Pending::of("fmi2EnterInitializationMode"), |out| {
            out.write_all(&[ENTER_INITIALIZATION])?;
            put_f64(out, start)?;
            put_f64(out, stop)
        });
        self.answer().map(drop)
    }
    fn exit_initialization(&mut self) -> Result<(), Error> {
        self.call(Pending::of("fmi2ExitInitializationMode"), |out| {
            out.write_all(&[EXIT_INITIALIZATION])
        });
        self.answer().map(drop)
    }
    // Sets and steps are answered too, but not waited for: their replies are read with the
    // next call that returns something (a get, or initialization), and the first failure among
    // them is that call's error, naming the call that failed. One step of a unit with its
    // exchange of outputs is one round trip.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        self.set((SET_REAL, "fmi2SetReal"), vrs, values, |out, v| {
            put_f64(out, v)
        })
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        self.set((SET_INTEGER, "fmi2SetInteger"), vrs, values, |out, v| {
            out.write_all(&v.to_le_bytes())
        })
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), Error> {
        self.set((SET_BOOLEAN, "fmi2SetBoolean"), vrs, values, |out, v| {
            out.write_all(&[u8::from(v)])
        })
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error> {
        let n = vrs.len().min(values.len());
        let cached = vrs[..n].iter().map(|vr| self.cache.get(vr).copied());
        if let Some(found) = cached.collect::<Option<Vec<f64>>>() {
            values[..n].copy_from_slice(&found);
            return Ok(());
        }
        for vr in &vrs[..n] {
            if !self.read.contains(vr) {
                self.read.push(*vr);
            }
        }
        let wanted = self.read.clone();
        self.call(Pending::of("fmi2GetReal"), |out| {
            out.write_all(&[GET_REAL])?;
            put_u32(out, wanted.len() as u32)?;
            wanted.iter().try_for_each(|vr| put_u32(out, *vr))
        });
        let got = self.answer()?;
        if got.len() != wanted.len() {
            let what = format!(
                "fmi2GetReal: the unit's process answered {} values for {}",
                got.len(),
                wanted.len()
            );
            return Err(self.end(&Pending::of("fmi2GetReal"), what));
        }
        self.cache.extend(wanted.iter().copied().zip(got));
        for (value, vr) in values[..n].iter_mut().zip(vrs) {
            *value = self.cache[vr];
        }
        Ok(())
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), Error> {
        if let Some(gone) = &self.gone {
            return Err(gone.clone());
        }
        let pending = Pending {
            call: "fmi2DoStep",
            step: Some((time, step)),
        };
        self.call(pending, |out| {
            out.write_all(&[DO_STEP])?;
            put_f64(out, time)?;
            put_f64(out, step)
        });
        Ok(())
    }
}

impl Drop for Isolated {
    fn drop(&mut self) {
        // Closing the pipe ends the child's loop: it frees the instance and exits. One that has
        // not ended within the call timeout is killed. Then `_dir` is removed.
        if let Some(mut pipe) = self.to_child.take() {
            let _ = pipe.flush();
        }
        let deadline = std::time::Instant::now() + self.timeout;
        loop {
            match self.child.try_wait() {
                Ok(Some(_)) => break,
                Ok(None) if std::time::Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(1))
                }
                _ => {
                    let _ = self.child.kill();
                    let _ = self.child.wait();
                    break;
                }
            }
        }
    }
}

// ---- the child's side ------------------------------------------------------------------------

/// `drillsim unit-host DIR BINARY GUID NAME`: instantiate the library and answer the master's
/// calls until the pipe closes. Not for users: [`Isolated`] starts it.
pub fn host(dir: &Path, binary: &str, guid: &str, name: &str) -> std::process::ExitCode {
    let Ok(mut replies) = protocol_stdout() else {
        eprintln!("drillsim unit-host: cannot set up the reply pipe");
        return std::process::ExitCode::FAILURE;
    };
    let mut requests = BufReader::new(Requests(std::io::stdin()));
    let slave = FmuSlave::instantiate(dir, binary, guid, Vec::new(), name, None)
        .map_err(|e| format!("{name}: {e}"));
    let reply = |out: &mut BufWriter<std::fs::File>,
                 result: Result<Vec<f64>, String>|
     -> std::io::Result<()> {
        match result {
            Ok(values) => {
                out.write_all(&[REPLY_OK])?;
                put_u32(out, values.len() as u32)?;
                values.iter().try_for_each(|v| put_f64(out, *v))?;
            }
            Err(message) => {
                out.write_all(&[REPLY_ERROR])?;
                put_u32(out, message.len() as u32)?;
                out.write_all(message.as_bytes())?;
            }
        }
        Ok(())
    };
    let mut slave = match slave {
        Ok(slave) => {
            if reply(&mut replies, Ok(Vec::new()))
                .and_then(|()| replies.flush())
                .is_err()
            {
                return std::process::ExitCode::FAILURE;
            }
            slave
        }
        Err(e) => {
            let _ = reply(&mut replies, Err(e)).and_then(|()| replies.flush());
            return std::process::ExitCode::FAILURE;
        }
    };
    loop {
        // Replies go out when the master waits: when no request is buffered any more.
        if requests.buffer().is_empty() && replies.flush().is_err() {
            return std::process::ExitCode::FAILURE;
        }
        let Ok([op]) = take::<1>(&mut requests) else {
            return std::process::ExitCode::SUCCESS; // the master closed the pipe
        };
        // Before any call but a set, the replies so far go out: if this call crashes the
        // process, the first call the master has no reply for is this one, and the error names
        // it. (Sets are answered in the batch: a crash in one is still named a set.)
        if !matches!(op, SET_REAL | SET_INTEGER | SET_BOOLEAN) && replies.flush().is_err() {
            return std::process::ExitCode::FAILURE;
        }
        let result = match serve(op, &mut requests, &mut slave) {
            Ok(result) => result,
            Err(e) => {
                eprintln!("drillsim unit-host {name}: {e}");
                return std::process::ExitCode::FAILURE;
            }
        };
        if reply(&mut replies, result).is_err() {
            return std::process::ExitCode::FAILURE;
        }
    }
}

/// One request's result; `Err` for a broken frame.
fn serve(
    op: u8,
    from: &mut impl Read,
    slave: &mut FmuSlave,
) -> std::io::Result<Result<Vec<f64>, String>> {
    // What goes over the pipe is the error's text.
    let none = |r: Result<(), Error>| r.map(|()| Vec::new()).map_err(String::from);
    Ok(match op {
        ENTER_INITIALIZATION => {
            let (start, stop) = (get_f64(from)?, get_f64(from)?);
            none(slave.enter_initialization(start, stop))
        }
        EXIT_INITIALIZATION => none(slave.exit_initialization()),
        SET_REAL | SET_INTEGER | SET_BOOLEAN => {
            let n = get_count(from)?;
            let mut vrs = Vec::with_capacity(n);
            let result = match op {
                SET_REAL => {
                    let mut values = Vec::with_capacity(n);
                    for _ in 0..n {
                        vrs.push(get_u32(from)?);
                        values.push(get_f64(from)?);
                    }
                    slave.set_real(&vrs, &values)
                }
                SET_INTEGER => {
                    let mut values = Vec::with_capacity(n);
                    for _ in 0..n {
                        vrs.push(get_u32(from)?);
                        values.push(i32::from_le_bytes(take::<4>(from)?));
                    }
                    slave.set_integer(&vrs, &values)
                }
                _ => {
                    let mut values = Vec::with_capacity(n);
                    for _ in 0..n {
                        vrs.push(get_u32(from)?);
                        values.push(take::<1>(from)?[0] != 0);
                    }
                    slave.set_boolean(&vrs, &values)
                }
            };
            none(result)
        }
        GET_REAL => {
            let n = get_count(from)?;
            let vrs = (0..n)
                .map(|_| get_u32(from))
                .collect::<Result<Vec<_>, _>>()?;
            let mut values = vec![0.0; n];
            slave
                .get_real(&vrs, &mut values)
                .map(|()| values)
                .map_err(String::from)
        }
        DO_STEP => {
            let (time, step) = (get_f64(from)?, get_f64(from)?);
            none(slave.do_step(time, step))
        }
        other => return Err(std::io::Error::other(format!("unknown request {other}"))),
    })
}

/// The replies' pipe: a copy of stdout, with stdout itself pointed at stderr, so that what the
/// unit's library prints goes to the terminal and not into the protocol. SIGINT and SIGTERM
/// are ignored: Ctrl-C reaches the whole process group, and it is the master that stops the run
/// cleanly (the child ends when the master closes the pipe, or when it is gone).
#[cfg(unix)]
fn protocol_stdout() -> std::io::Result<BufWriter<std::fs::File>> {
    use std::os::fd::AsFd;
    let copy = std::io::stdout().as_fd().try_clone_to_owned()?;
    // SAFETY: plain descriptor and signal calls on descriptors this process owns.
    unsafe {
        if libc::dup2(2, 1) < 0 {
            return Err(std::io::Error::last_os_error());
        }
        libc::signal(libc::SIGINT, libc::SIG_IGN);
        libc::signal(libc::SIGTERM, libc::SIG_IGN);
    }
    Ok(BufWriter::new(std::fs::File::from(copy)))
}

#[cfg(not(unix))]
fn protocol_stdout() -> std::io::Result<BufWriter<std::fs::File>> {
    use std::os::windows::io::AsHandle;
    let copy = std::io::stdout().as_handle().try_clone_to_owned()?;
    Ok(BufWriter::new(std::fs::File::from(copy)))
}
