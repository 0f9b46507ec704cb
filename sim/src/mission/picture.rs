//! The target picture a mission plans from: the targets' true states, simulated AIS broadcasts
//! (each target sends a type 19 report every `ais_interval_s` once its `appears_s` has passed,
//! decoded by [`AisDecoder`] into a dead-reckoned [`TargetTable`], exactly the path a live feed
//! takes), or a recorded NMEA stream replayed on the mission clock.

use planning::dynamic::Target;

use crate::ais::{AisDecoder, AisStats, Broadcast, LocalFrame, TargetTable};
use crate::mission::MissionSettings;

/// What the own ship knows of the targets, step by step (module docs).
pub struct Picture {
    ais: Option<(AisDecoder, TargetTable)>,
    ais_interval_s: Option<f64>,
    appears_s: Vec<f64>,
    replay: Option<(Vec<(f64, String)>, LocalFrame)>,
    frame: LocalFrame,
    replayed: usize,
    replay_ids: Vec<u32>,
    next_broadcast: Vec<f64>,
}

impl Picture {
    /// The picture a mission with `settings` sees of `n_targets` simulated targets.
    ///
    /// ```
    /// use planning::dynamic::{Target, TargetSize};
    /// let settings = sim::mission::MissionSettings::default();
    /// let mut picture = sim::mission::picture::Picture::new(&settings, 1);
    /// let size = TargetSize::LengthWidth { length: 6.0, width: 3.0 };
    /// let mut truth = vec![Target { position: Default::default(), speed_mps: 1.0, course_deg: 0.0, size }];
    /// assert_eq!(picture.at(0.0, &mut truth).len(), 1); // perfect: the truth itself
    /// ```
    pub fn new(settings: &MissionSettings, n_targets: usize) -> Picture {
        // simulated broadcasts need a datum to encode positions: any will do
        let frame = settings.ais_replay.as_ref().map_or(LocalFrame::new(50.0, -4.0), |r| r.1);
        let ais = (settings.ais_interval_s.is_some() || settings.ais_replay.is_some())
            .then(|| (AisDecoder::new(), TargetTable::new(frame, 60.0)));
        Picture {
            ais,
            ais_interval_s: settings.ais_interval_s,
            appears_s: settings.appears_s.clone(),
            replay: settings.ais_replay.clone(),
            frame,
            replayed: 0,
            replay_ids: vec![],
            next_broadcast: vec![0.0; n_targets],
        }
    }

    /// The picture at mission time `t_s`, as `(target index, state)`: `truth` holds the targets'
    /// true states (a replayed stream replaces them with its own tracks, indexed by MMSI in order
    /// of first appearance).
    pub fn at(&mut self, t_s: f64, truth: &mut Vec<Target>) -> Vec<(usize, Target)> {
        let t = t_s;
        match (&mut self.ais, self.ais_interval_s) {
            (Some((decoder, table)), _) if self.replay.is_some() => {
                let lines = &self.replay.as_ref().map_or(&[][..], |r| &r.0[..]);
                while let Some((at, line)) = lines.get(self.replayed).filter(|l| l.0 <= t + 1e-9) {
                    for m in decoder.push_line(line) {
                        table.update(&m, *at);
                    }
                    self.replayed += 1;
                }
                table.drop_stale(t);
                let seen = table.targets(t);
                for (mmsi, _) in &seen {
                    if !self.replay_ids.contains(mmsi) {
                        self.replay_ids.push(*mmsi);
                    }
                }
                *truth = seen.iter().map(|x| x.1).collect();
                seen.into_iter()
                    .map(|(mmsi, tg)| (self.replay_ids.iter().position(|m| *m == mmsi).unwrap_or(0), tg))
                    .collect()
            }
            (Some((decoder, table)), Some(every)) => {
                for (k, tg) in truth.iter().enumerate() {
                    let appears = self.appears_s.get(k).copied().unwrap_or(0.0);
                    if t + 1e-9 >= appears && t + 1e-9 >= self.next_broadcast[k] {
                        self.next_broadcast[k] = t + every;
                        let b = Broadcast::of_target(k, tg, &self.frame, t);
                        for m in decoder.push_line(&b.sentence()) {
                            table.update(&m, t);
                        }
                    }
                }
                table.drop_stale(t);
                table.targets(t).into_iter().map(|(mmsi, tg)| ((mmsi - 200_000_000) as usize, tg)).collect()
            }
            _ => truth.iter().copied().enumerate().collect(),
        }
    }

    /// The AIS decoder's counts (`None` with a perfect picture).
    pub fn ais_stats(&self) -> Option<AisStats> {
        self.ais.as_ref().map(|a| a.0.stats())
    }
}
