//! `dgpmp2 boat`: a companion that plays the boat to `dgpmp2 run` across processes, as a boat's
//! own components would. It flies the mission file's scenario in (scaled) real time: its hull model
//! starts at the scenario's start and steers to the autopilot orders it hears (`HSC` heading,
//! `$PDGPS` speed) on the mission's autopilot address, the targets move as the scenario says, and
//! it sends the own fix (`RMC`, `HDT`, `ROT`) and every target's AIS (type 19) to the mission's
//! NMEA input (sent by UDP, or served on TCP as a multiplexer does), or, for a mission whose only
//! input is its ROS 1 node, publishes its odometry and the targets there. It measures what the
//! in-process `sim` measures (separations from the true states, hull contact, arrival) and the
//! checker judges the track it sailed.
//!
//! It waits for the first order before its clock starts (sending the start's fix and the AIS
//! meanwhile), so the planner's start-up time is not flown.

use std::time::{Duration, Instant};

use sim::mission::{Mission, MissionResult};
use sim::scenario::{Judged, MissionOptions};

use crate::Error;
use crate::config::{Endpoint, LiveMission};
use crate::faults::{Fault, Injector};
use crate::link::{Inbox, Outlet, TcpFanout};
use crate::nmea::{Heard, heard_order};
use crate::ros::RosBoat;

/// How the boat plays.
#[derive(Debug, Clone, PartialEq)]
pub struct BoatOptions {
    /// Mission seconds per wall-clock second.
    pub time_scale: f64,
    /// Give up after this many mission seconds.
    pub max_time_s: f64,
    /// Each target broadcasts its AIS report every this many seconds.
    pub ais_interval_s: f64,
    /// Own fixes per second.
    pub fix_hz: f64,
    /// Give up when no order has come in this many wall-clock seconds from the start.
    pub first_order_timeout_s: f64,
    /// Our MMSI (sent as `!AIVDO` with the fix) — none: no own AIS.
    pub own_mmsi: Option<u32>,
    /// Faults injected into what is sent ([`crate::faults`]).
    pub faults: Vec<Fault>,
    /// The seed of the random faults.
    pub seed: u64,
    /// Where the fix and the AIS go (default: the mission's first NMEA input; give gpsd's UDP
    /// device here when `run` reads gpsd).
    pub feed: Option<Endpoint>,
}

impl Default for BoatOptions {
    fn default() -> Self {
        BoatOptions {
            time_scale: 1.0,
            max_time_s: 600.0,
            ais_interval_s: 2.0,
            fix_hz: 10.0,
            first_order_timeout_s: 60.0,
            own_mmsi: None,
            faults: vec![],
            seed: 1,
            feed: None,
        }
    }
}

/// Where the boat's NMEA goes.
enum Feed {
    Udp(Outlet),
    Tcp(TcpFanout),
    Ros(RosBoat),
}

impl Feed {
    /// Where the mission's planner listens (`options.feed` first).
    fn open(mission: &LiveMission, options: &BoatOptions) -> Result<Feed, Error> {
        Ok(match options.feed.or(mission.nmea_in.first().copied()) {
            Some(Endpoint::Udp(a)) => Feed::Udp(Outlet::open(Endpoint::Udp(a))?),
            Some(Endpoint::Tcp(a)) => Feed::Tcp(TcpFanout::bind(a)?),
            Some(Endpoint::Gpsd(a)) => {
                return Err(Error::invalid(
                    "--feed",
                    format!(
                        "the mission reads gpsd at {a}: give the boat gpsd's device to feed (--feed udp://host:port)"
                    ),
                ));
            }
            None => match &mission.ros {
                Some(ros) => Feed::Ros(RosBoat::start(ros)?),
                None => return Err(Error::invalid("input.nmea", "no input to feed")),
            },
        })
    }

    /// The own fix now, `utc_s` seconds after noon: its sentences to send (a ROS node publishes
    /// its odometry instead, at once).
    fn own(&self, m: &Mission<'_>, utc_s: f64, frame: &sim::ais::LocalFrame, mmsi: Option<u32>) -> Vec<String> {
        match self {
            Feed::Ros(r) => {
                r.publish_own(&m.own());
                vec![]
            }
            _ => own_lines(m, utc_s, frame, mmsi),
        }
    }

    /// The targets' AIS now: the sentences to send (a ROS node publishes them instead).
    fn targets(&self, truth: &[planning::dynamic::Target], frame: &sim::ais::LocalFrame, t: f64) -> Vec<String> {
        match self {
            Feed::Ros(r) => {
                r.publish_targets(truth);
                vec![]
            }
            _ => ais_lines(truth, frame, t),
        }
    }

    fn send(&mut self, lines: &[String]) {
        if lines.is_empty() {
            return;
        }
        match self {
            Feed::Udp(o) => {
                o.send(lines);
            }
            Feed::Tcp(f) => f.send(lines),
            Feed::Ros(_) => {}
        }
    }
}

/// The latest order heard.
#[derive(Debug, Default, Clone, Copy)]
struct Orders {
    heading_deg: Option<f64>,
    speed_mps: Option<f64>,
    heard: usize,
}

impl Orders {
    fn read(&mut self, inbox: &Inbox, until: Instant) {
        while let Some(r) = inbox.recv_until(until) {
            match heard_order(&r.line) {
                Some(Heard::Heading(h)) => self.heading_deg = Some(h),
                Some(Heard::Speed(v)) => self.speed_mps = Some(v),
                None => continue,
            }
            self.heard += 1;
        }
    }

    fn order(&self) -> Option<(f64, f64)> {
        self.heading_deg.zip(self.speed_mps).map(|(h, v)| (h.to_radians(), v))
    }
}

/// Plays the mission's scenario to a planner elsewhere (module docs) and judges what was sailed.
///
/// ```no_run
/// let mission = live::config::LiveMission::load("scenarios/live/ros_mission.toml".as_ref())?;
/// let options = live::boat::BoatOptions { time_scale: 10.0, ..Default::default() };
/// let (sailed, judged) = live::boat::play(&mission, &options)?;
/// assert!(sailed.reached_goal && !sailed.collided);
/// # Ok::<(), live::Error>(())
/// ```
pub fn play(mission: &LiveMission, options: &BoatOptions) -> Result<(MissionResult, Option<Judged>), Error> {
    planning::ranges::check("--time-scale", options.time_scale, (0.01, 1000.0), "×")?;
    planning::ranges::check("--ais-interval", options.ais_interval_s, (0.1, 600.0), "s")?;
    planning::ranges::check("--fix-hz", options.fix_hz, (0.1, 100.0), "Hz")?;
    let scenario = &mission.scenario;
    let sim_options = MissionOptions {
        model: mission.hull,
        colregs: mission.colregs,
        max_time_s: options.max_time_s,
        ..Default::default()
    };
    let settings = sim::scenario::mission_settings(scenario, &sim_options, None);
    let p = &scenario.problem;
    let mut targets = sim::target::models(&p.targets, &scenario.target_behaviours);
    // (the mission's own replanner is never called: the planner is the other process)
    let mut m =
        Mission::new(p, &scenario.settings, &mut targets, &settings, Box::new(sim::mission::Dgpmp2Replanner::new()))?;
    let mut feed = Feed::open(mission, options)?;
    // the autopilot's side of the orders' link: listening, on UDP or as a TCP server
    let (orders_in, server) = match mission.autopilot {
        Endpoint::Tcp(a) => {
            let (inbox, server) = Inbox::listen_tcp(a, 4096)?;
            (inbox, Some(server))
        }
        e => (Inbox::open(&[e], 4096)?, None),
    };
    let mut orders = Orders::default();
    let utc0 = wait_for_first_order(&mut m, &mut feed, &orders_in, &mut orders, mission, options)?;
    let (dt, frame) = (settings.dt_s, mission.frame);
    let (fix_every, ais_every) = (1.0 / options.fix_hz, options.ais_interval_s);
    let (mut next_fix, mut next_ais) = (0.0, 0.0);
    let start = Instant::now();
    let mut faults = Injector::new(options.faults.clone(), options.seed);
    loop {
        let t = m.time_s();
        let seen = m.observe();
        m.measure(&seen);
        if m.arrived() || m.out_of_time() {
            break;
        }
        let mut lines = vec![];
        if t + 1e-9 >= next_fix {
            next_fix += fix_every;
            if !faults.fix_lost(t) {
                lines.extend(feed.own(&m, utc0 + t + faults.time_offset(t), &frame, options.own_mmsi));
            }
        }
        if t + 1e-9 >= next_ais {
            next_ais += ais_every;
            lines.extend(feed.targets(&seen.truth, &frame, t));
        }
        if let Feed::Tcp(f) = &feed
            && faults.link_down(t)
        {
            f.drop_clients();
        }
        if let Some(server) = &server {
            server.set_down(faults.autopilot_down(t));
        }
        feed.send(&faults.apply(t, dt, lines));
        orders.read(&orders_in, start + Duration::from_secs_f64((t + dt) / options.time_scale));
        m.advance_by(orders.order());
    }
    let r = m.finish();
    let judged = sim::scenario::judge_run(scenario, &r, None);
    Ok((r, judged))
}

/// Sends the start's fix and the AIS until the first order comes (the boat's clock stands
/// still meanwhile; the receiver's does not: a fix's time never repeats); the UTC seconds waited.
fn wait_for_first_order(
    m: &mut Mission<'_>,
    feed: &mut Feed,
    orders_in: &Inbox,
    orders: &mut Orders,
    mission: &LiveMission,
    options: &BoatOptions,
) -> Result<f64, Error> {
    let give_up = Instant::now() + Duration::from_secs_f64(options.first_order_timeout_s);
    let wall = |mission_s: f64| Duration::from_secs_f64(mission_s / options.time_scale);
    let waiting = Instant::now();
    let utc_waited = || waiting.elapsed().as_secs_f64() * options.time_scale;
    let mut ais_at = Instant::now();
    while orders.order().is_none() {
        let seen = m.observe();
        let mut lines = feed.own(m, utc_waited(), &mission.frame, options.own_mmsi);
        if Instant::now() >= ais_at {
            lines.extend(feed.targets(&seen.truth, &mission.frame, 0.0));
            ais_at += wall(options.ais_interval_s);
        }
        feed.send(&lines);
        orders.read(orders_in, Instant::now() + wall(1.0 / options.fix_hz));
        if Instant::now() >= give_up {
            return Err(Error::invalid(
                "output.autopilot",
                format!(
                    "no order (HSC and $PDGPS) heard on {:?} in {} s",
                    mission.autopilot, options.first_order_timeout_s
                ),
            ));
        }
    }
    Ok(utc_waited())
}

/// The own fix's sentences now, `t` seconds after noon UTC (and our `!AIVDO` with an MMSI).
fn own_lines(m: &Mission<'_>, t: f64, frame: &sim::ais::LocalFrame, mmsi: Option<u32>) -> Vec<String> {
    let own = m.own();
    let mut lines = crate::nmea::fix_sentences(
        "GP",
        own.position,
        own.velocity(),
        own.heading.to_degrees(),
        own.nu.z.to_degrees(),
        frame,
        43_200.0 + t,
    );
    if let Some(mmsi) = mmsi {
        let (lat, lon) = frame.to_geodetic(own.position);
        let v = own.velocity();
        let b = sim::ais::Broadcast {
            mmsi,
            lat_deg: lat,
            lon_deg: lon,
            sog_knots: v.norm() / crate::nmea::KNOT_MPS,
            cog_deg: v.x.atan2(v.y).to_degrees().rem_euclid(360.0),
            second: (t as u64 % 60) as u8,
            name: "OWN SHIP".into(),
            dimensions: [3, 2, 1, 1],
        };
        // the same report as our own transponder's: VDO, checksummed again
        let vdm = b.sentence();
        let body = vdm.trim_start_matches('!').split('*').next().unwrap_or("").replacen("AIVDM", "AIVDO", 1);
        lines.push(format!("!{body}*{:02X}", crate::nmea::checksum(&body)));
    }
    lines
}

/// Every target's AIS report now (MMSIs `200000000 + k`, as the simulated AIS of `sim`).
fn ais_lines(truth: &[planning::dynamic::Target], frame: &sim::ais::LocalFrame, t: f64) -> Vec<String> {
    truth.iter().enumerate().map(|(k, tg)| sim::ais::Broadcast::of_target(k, tg, frame, t).sentence()).collect()
}
