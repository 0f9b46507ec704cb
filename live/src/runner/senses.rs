//! What the run hears: the own fix and the AIS picture, from NMEA, gpsd's JSON or the ROS node's
//! lines, with the alarms they raise.

use std::io::Write;
use std::time::{Duration, Instant};

use super::{Clock, alarm_json, emit};
use crate::Error;
use crate::config::LiveMission;
use crate::gpsd::Report;
use crate::link::Inbox;
use crate::nmea::{OwnShipFix, OwnShipState};
use crate::tracker::Tracker;

/// The own fix and the AIS picture, and the alarms they raised.
pub(super) struct Senses {
    pub(super) fix: OwnShipFix,
    pub(super) tracker: Tracker,
    pub(super) alarms: usize,
    /// gpsd lines that were not the JSON objects expected.
    pub(super) gpsd_rejected: usize,
}

impl Senses {
    /// One line received at `t`: AIS to the tracker (its alarms to `status`), the rest to the fix.
    pub(super) fn read(&mut self, line: &str, t: f64, status: &mut dyn Write) {
        let own = self.fix.state(t).map(|f| f.position);
        let alarms = if line.starts_with('!') {
            self.tracker.push_line(line, t, own)
        } else if line.starts_with('{') {
            match crate::gpsd::parse(line) {
                Ok(Report::Fix { lat_deg, lon_deg, course_deg, speed_mps }) => {
                    let _ = self.fix.push_fix(lat_deg, lon_deg, speed_mps, course_deg, t);
                    vec![]
                }
                Ok(Report::Heading(h)) => {
                    let _ = self.fix.push_heading(h, t);
                    vec![]
                }
                Ok(Report::Ais(messages)) => {
                    messages.iter().flat_map(|m| self.tracker.push_message(m, t, own)).collect()
                }
                Ok(Report::NoFix | Report::Other(_)) => vec![],
                Err(_) => {
                    self.gpsd_rejected += 1;
                    vec![]
                }
            }
        } else {
            let _ = self.fix.push(line, t);
            vec![]
        };
        for a in alarms {
            self.alarms += 1;
            emit(status, alarm_json(t, &a));
        }
    }

    /// Reads until the first fix (or fails after `timeout_s` wall-clock seconds), then listens to
    /// the traffic for the mission's `listen_s`; the fix then.
    pub(super) fn listen(
        &mut self,
        inbox: &Inbox,
        clock: &Clock,
        timeout_s: f64,
        mission: &LiveMission,
    ) -> Result<OwnShipState, Error> {
        let first = self.first_fix(inbox, clock, timeout_s, mission)?;
        let listen_until = clock.now() + mission.listen_s;
        while clock.now() < listen_until {
            if let Some(r) = inbox.recv_until(clock.instant(listen_until)) {
                self.read(&r.line, clock.at(r.at), &mut std::io::sink());
            }
        }
        Ok(self.fix.state(clock.now()).unwrap_or(first))
    }

    /// Reads until the first fix, or fails after `timeout_s` wall-clock seconds.
    fn first_fix(
        &mut self,
        inbox: &Inbox,
        clock: &Clock,
        timeout_s: f64,
        mission: &LiveMission,
    ) -> Result<OwnShipState, Error> {
        let give_up = Instant::now() + Duration::from_secs_f64(timeout_s);
        loop {
            if let Some(r) = inbox.recv_until(give_up.min(Instant::now() + Duration::from_millis(100))) {
                let t = clock.at(r.at);
                self.read(&r.line, t, &mut std::io::sink());
                if let Some(s) = self.fix.state(t) {
                    return Ok(s);
                }
            }
            if Instant::now() >= give_up {
                let inputs: Vec<String> = mission.nmea_in.iter().map(|e| format!("{e:?}")).collect();
                return Err(Error::invalid(
                    "input.nmea",
                    format!("no own fix (RMC or GGA) in {timeout_s} s on {}", inputs.join(", ")),
                ));
            }
        }
    }
}
