//! Faults the companion boat can inject into what it sends (`dgpmp2 boat --fault`), to test how
//! `dgpmp2 run` survives them: each active between two mission times, applied line by line with a
//! seeded generator (the same seed, the same faults).

use std::collections::VecDeque;

use crate::Error;

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The own fix is not sent (the GNSS receiver lost its fix or its cable); AIS still is.
    FixLoss,
    /// Each line is lost with this probability.
    Drop(f64),
    /// Every line is sent twice.
    Duplicate,
    /// Each line has one character changed with this probability (its checksum fails), and as many
    /// garbage lines are sent beside it.
    Corrupt(f64),
    /// Lines are sent in the reverse order of the batch before.
    Reorder,
    /// Lines arrive this many seconds late.
    Delay(f64),
    /// This many extra sentences per mission second: sentences the planner does not read
    /// (satellites in view) and AIS reports of vessels 50 km away.
    Burst(f64),
    /// Nothing is sent (a multiplexer restarting); a TCP feed drops its clients at the start.
    LinkDown,
    /// The autopilot's TCP server is down (its link restarting): the planner's connection drops
    /// and is refused until it comes back.
    AutopilotDown,
    /// The GNSS time in the fixes jumps by this many seconds (a receiver's clock reset).
    TimeJump(f64),
}

/// One fault and when it is active, mission seconds `[from_s, to_s)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// What goes wrong.
    pub kind: FaultKind,
    /// From, seconds.
    pub from_s: f64,
    /// Until, seconds.
    pub to_s: f64,
}

impl Fault {
    /// `KIND[=VALUE]@FROM-TO`: `fix-loss@10-25`, `drop=0.3@0-600`, `duplicate@0-600`,
    /// `corrupt=0.1@0-600`, `reorder@0-600`, `delay=0.5@0-600`, `burst=2000@20-30`,
    /// `link-down@15-18`, `autopilot-down@15-18`, `time-jump=-86400@10-600`.
    ///
    /// ```
    /// use live::faults::{Fault, FaultKind};
    /// let f = Fault::parse("drop=0.3@10-20")?;
    /// assert_eq!((f.kind, f.from_s, f.to_s), (FaultKind::Drop(0.3), 10.0, 20.0));
    /// assert!(Fault::parse("drop=3@10-20").unwrap_err().to_string().contains("[0, 1]"));
    /// # Ok::<(), live::Error>(())
    /// ```
    pub fn parse(text: &str) -> Result<Fault, Error> {
        let bad = |why: &str| Error::invalid("--fault", format!("'{text}': {why}"));
        let (what, when) = text.split_once('@').ok_or_else(|| bad("not KIND[=VALUE]@FROM-TO"))?;
        let (from_s, to_s) = when
            .split_once('-')
            .and_then(|(a, b)| Some((a.parse::<f64>().ok()?, b.parse::<f64>().ok()?)))
            .filter(|(a, b)| a.is_finite() && b.is_finite() && *a >= 0.0 && b > a)
            .ok_or_else(|| bad("the window is not FROM-TO seconds with 0 <= FROM < TO"))?;
        let (name, value) = match what.split_once('=') {
            Some((n, v)) => (n, Some(v.parse::<f64>().map_err(|_| bad("the value is not a number"))?)),
            None => (what, None),
        };
        let in_range = |v: Option<f64>, lo: f64, hi: f64, range: &str| match v {
            Some(v) if v >= lo && v <= hi => Ok(v),
            _ => Err(bad(&format!("{name} needs =VALUE in {range}"))),
        };
        let kind = match name {
            "fix-loss" => FaultKind::FixLoss,
            "drop" => FaultKind::Drop(in_range(value, 0.0, 1.0, "[0, 1]")?),
            "duplicate" => FaultKind::Duplicate,
            "corrupt" => FaultKind::Corrupt(in_range(value, 0.0, 1.0, "[0, 1]")?),
            "reorder" => FaultKind::Reorder,
            "delay" => FaultKind::Delay(in_range(value, 0.0, 60.0, "[0, 60] s")?),
            "burst" => FaultKind::Burst(in_range(value, 0.0, 100_000.0, "[0, 100000] per second")?),
            "link-down" => FaultKind::LinkDown,
            "autopilot-down" => FaultKind::AutopilotDown,
            "time-jump" => FaultKind::TimeJump(in_range(value, -1e6, 1e6, "[-1000000, 1000000] s")?),
            _ => {
                return Err(bad(
                    "the kind is not one of fix-loss, drop, duplicate, corrupt, reorder, delay, burst, link-down, \
                     autopilot-down, time-jump",
                ));
            }
        };
        Ok(Fault { kind, from_s, to_s })
    }

    fn active(&self, t: f64) -> bool {
        t >= self.from_s && t < self.to_s
    }
}

/// Applies faults to the boat's lines (module docs).
#[derive(Debug, Clone)]
pub struct Injector {
    faults: Vec<Fault>,
    rng: u64,
    delayed: VecDeque<(f64, String)>,
    held: Vec<String>,
    burst_due: f64,
}

/// Most lines held back by a delay; beyond it the oldest go (a link's buffer is finite too).
const MAX_DELAYED: usize = 100_000;

impl Injector {
    /// The faults, with a seed for the random ones.
    pub fn new(faults: Vec<Fault>, seed: u64) -> Injector {
        Injector { faults, rng: seed | 1, delayed: VecDeque::new(), held: vec![], burst_due: 0.0 }
    }

    fn uniform(&mut self) -> f64 {
        // xorshift64*
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        (self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The fix is being lost at `t`.
    pub fn fix_lost(&self, t: f64) -> bool {
        self.faults.iter().any(|f| f.kind == FaultKind::FixLoss && f.active(t))
    }

    /// The autopilot's server is down at `t`.
    pub fn autopilot_down(&self, t: f64) -> bool {
        self.faults.iter().any(|f| f.kind == FaultKind::AutopilotDown && f.active(t))
    }

    /// How far the GNSS time is off at `t`, seconds.
    pub fn time_offset(&self, t: f64) -> f64 {
        self.faults
            .iter()
            .filter(|f| f.active(t))
            .map(|f| if let FaultKind::TimeJump(s) = f.kind { s } else { 0.0 })
            .sum()
    }

    /// The link is down at `t`.
    pub fn link_down(&self, t: f64) -> bool {
        self.faults.iter().any(|f| f.kind == FaultKind::LinkDown && f.active(t))
    }

    /// The lines to send at `t` (after `dt` seconds since the last call) for `lines` (the fix
    /// already left out while it is lost).
    pub fn apply(&mut self, t: f64, dt: f64, lines: Vec<String>) -> Vec<String> {
        if self.link_down(t) {
            return vec![];
        }
        let active: Vec<FaultKind> = self.faults.iter().filter(|f| f.active(t)).map(|f| f.kind).collect();
        let mut out = Vec::with_capacity(lines.len());
        for line in lines {
            let mut line = line;
            if let Some(p) = active.iter().find_map(|k| if let FaultKind::Drop(p) = k { Some(*p) } else { None })
                && self.uniform() < p
            {
                continue;
            }
            if let Some(p) = active.iter().find_map(|k| if let FaultKind::Corrupt(p) = k { Some(*p) } else { None })
                && self.uniform() < p
            {
                let k = 1 + (self.uniform() * (line.len().saturating_sub(4)) as f64) as usize;
                let mut bytes = line.into_bytes();
                if let Some(b) = bytes.get_mut(k) {
                    *b = if *b == b'7' { b'3' } else { b'7' };
                }
                line = String::from_utf8_lossy(&bytes).into_owned();
                out.push("#@!garbage\u{7f}%%,,".to_string());
            }
            if active.contains(&FaultKind::Duplicate) {
                out.push(line.clone());
            }
            out.push(line);
        }
        if let Some(rate) = active.iter().find_map(|k| if let FaultKind::Burst(r) = k { Some(*r) } else { None }) {
            self.burst_due += rate * dt;
            while self.burst_due >= 1.0 {
                self.burst_due -= 1.0;
                out.push(burst_line(self.uniform()));
            }
        }
        if active.contains(&FaultKind::Reorder) {
            let before = std::mem::replace(&mut self.held, out);
            out = before.into_iter().rev().collect();
        } else if !self.held.is_empty() {
            let mut held = std::mem::take(&mut self.held);
            held.append(&mut out);
            out = held;
        }
        if let Some(d) = active.iter().find_map(|k| if let FaultKind::Delay(d) = k { Some(*d) } else { None }) {
            for l in out.drain(..) {
                if self.delayed.len() == MAX_DELAYED {
                    self.delayed.pop_front();
                }
                self.delayed.push_back((t + d, l));
            }
        }
        while self.delayed.front().is_some_and(|(at, _)| *at <= t) {
            if let Some((_, l)) = self.delayed.pop_front() {
                out.push(l);
            }
        }
        out
    }
}

/// One sentence of a burst: satellites in view (read by nobody here) or a far vessel's AIS.
fn burst_line(u: f64) -> String {
    if u < 0.5 {
        let data = "GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00";
        format!("${data}*{:02X}", crate::nmea::checksum(data))
    } else {
        let b = sim::ais::Broadcast {
            mmsi: 300_000_000 + (u * 1e6) as u32,
            lat_deg: 50.45,
            lon_deg: -4.0,
            sog_knots: 10.0,
            cog_deg: 90.0,
            second: 0,
            name: "FAR AWAY".into(),
            dimensions: [50, 50, 10, 10],
        };
        b.sentence()
    }
}
