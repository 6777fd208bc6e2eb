//! The one function that changes the state ([`update`]): it applies a [`Msg`] to the [`App`]
//! and may return an [`Effect`], work with side effects (file I/O, threads) that the runtime
//! carries out and answers with another message. The components' operations it calls are
//! methods of [`App`] in their modules ([`super::edit`], [`super::prompt`], [`super::overlay`],
//! [`super::timeline`]).
//!
//! **Units** as in [`super::edit`]. **Limits.** After every message the selected satellite's
//! budget is brought up to date (recomputed only if the mission or the selection changed).

use super::app::{App, Overlay, Pending, RunStatus, STEPS_M, Screen};
use super::msg::{Effect, Msg};
use super::prompt::{Prompt, PromptKind};
use super::results::ResultsTable;
use super::track::Remembered;

/// The one function that changes the state. It returns the work, if any, that the runtime
/// must do; the runtime answers with a message.
pub fn update(app: &mut App, msg: Msg) -> Option<Effect> {
    let effect = handle(app, msg);
    app.budget.refresh(&app.mission, app.selected);
    effect
}

/// [`update`] without the budget's refresh.
fn handle(app: &mut App, msg: Msg) -> Option<Effect> {
    match msg {
        Msg::Quit => return app.guard(Pending::Quit),
        Msg::ToggleHelp => {
            app.overlay = match app.overlay {
                Overlay::Help => Overlay::None,
                _ => Overlay::Help,
            };
        }
        Msg::Escape => match (&app.overlay, &app.run, app.screen) {
            // A sensor's prompt goes back to the list it was opened from.
            (
                Overlay::Prompt(Prompt {
                    kind: PromptKind::Sensor(_),
                    ..
                }),
                ..,
            ) => app.overlay = Overlay::Sensors,
            (Overlay::None, RunStatus::Running { .. }, _) => return cancel_run(app),
            (Overlay::None, _, Screen::Results) => app.screen = Screen::Editor,
            (Overlay::None, _, Screen::Editor) => app.message = None,
            _ => {
                app.overlay = Overlay::None;
                app.after_save = None;
            }
        },
        Msg::FocusNext => app.focus = app.focus.next(app.timeline_shown()),
        Msg::FocusPrev => app.focus = app.focus.prev(app.timeline_shown()),
        Msg::SelectNext => {
            app.selected = (app.selected + 1) % (app.mission.satellites.len() + 1);
        }
        Msg::SelectPrev => {
            let n = app.mission.satellites.len() + 1;
            app.selected = (app.selected + n - 1) % n;
        }
        Msg::SelectTarget => app.selected = app.mission.satellites.len(),
        Msg::Nudge { axis, sign } => {
            let mut p = app.selected_position();
            p[axis] += sign * app.step_m();
            if let Err(e) = app.set_position(p) {
                app.error(e);
            }
        }
        Msg::NudgeView { view_axis, sign } => {
            let (across, up, depth) = app.geometry.projection.axes();
            let axis = [across, up, depth][view_axis];
            // PgUp moves towards the viewer, whichever way the depth axis points.
            let sign = if view_axis == 2 {
                sign * app.geometry.projection.depth_sign()
            } else {
                sign
            };
            return update(app, Msg::Nudge { axis, sign });
        }
        Msg::StepUp => {
            app.step = (app.step + 1).min(STEPS_M.len() - 1);
            app.info(format!("step {} m", STEPS_M[app.step]));
        }
        Msg::StepDown => {
            app.step = app.step.saturating_sub(1);
            app.info(format!("step {} m", STEPS_M[app.step]));
        }
        Msg::NextProjection => app.geometry.projection = app.geometry.projection.next(),
        Msg::ToggleFit => {
            app.geometry.fit_target = !app.geometry.fit_target;
            app.info(if app.geometry.fit_target {
                "geometry: the formation and the target"
            } else {
                "geometry: zoomed on the formation (the lines of sight lead to the target)"
            });
        }
        Msg::EditCoordinates => app.open_prompt(PromptKind::Coordinates),
        Msg::NextTargetKind => app.next_target_kind(),
        Msg::StepTime { sign, large } => {
            let t = app.preview_t_s + sign * app.time_step_s(large);
            app.set_time(t);
        }
        Msg::EditTime => app.open_prompt(PromptKind::Time),
        Msg::Rename => app.open_prompt(PromptKind::Rename),
        Msg::EditGains => app.open_prompt(PromptKind::Gains),
        Msg::EditInertia => app.open_prompt(PromptKind::Inertia),
        Msg::ToggleSensing => app.toggle_sensing(),
        Msg::EditSensors => match &app.mission.sensors {
            Some(_) => app.overlay = Overlay::Sensors,
            None => app.error(
                "the mission has no sensors: E switches to Estimated, which adds seed 2's gyro and star trackers",
            ),
        },
        Msg::SensorCursor { down } => {
            let n = app.sensor_list().len();
            let at = app.sensors_list.cursor.min(n.saturating_sub(1));
            app.sensors_list.cursor = if down {
                (at + 1).min(n.saturating_sub(1))
            } else {
                at.saturating_sub(1)
            };
        }
        Msg::EditSensorField => {
            if let Some(field) = app.sensor_field() {
                app.open_prompt(PromptKind::Sensor(field));
            }
        }
        Msg::AddSatellite => app.add_satellite(),
        Msg::DeleteSatellite => {
            if app.target_selected() {
                app.error("the target cannot be deleted");
            } else if app.mission.satellites.len() == 1 {
                app.error("the last satellite cannot be deleted");
            } else {
                let i = app.selected;
                let name = app.selected_name();
                app.edit(&format!("deleted {name}"), |m| {
                    m.satellites.remove(i);
                });
                app.selected = i.min(app.mission.satellites.len() - 1);
                app.info(format!("deleted {name} (u undoes)"));
            }
        }
        Msg::Undo => match app.undo.pop() {
            Some(step) => {
                let what = app.restore(step, |app| &mut app.redo);
                app.info(format!("undone: {what} ({} more; U redoes)", app.undo.len()));
            }
            None => app.error("nothing to undo"),
        },
        Msg::Redo => match app.redo.pop() {
            Some(step) => {
                let what = app.restore(step, |app| &mut app.undo);
                app.info(format!("redone: {what} ({} more)", app.redo.len()));
            }
            None => app.error("nothing to redo"),
        },
        Msg::Run => {
            if matches!(app.run, RunStatus::Running { .. }) {
                app.error("a run is already in progress (Esc cancels it)");
            } else if let Err(e) = app.start_plan() {
                app.error(format!("cannot run: {e}"));
            } else if let Some(p) = &app.preview.problem {
                let p = p.clone();
                app.error(format!("cannot run: {p}"));
            } else {
                app.run = RunStatus::Running {
                    t_s: 0.0,
                    duration_s: app.mission.sim.duration_s,
                    cancelling: false,
                };
                app.info("simulating … (Esc cancels)");
                app.results.starting = Some(app.mission.clone());
                let label = if app.is_modified() {
                    format!("{}{}", app.label(), crate::report::folder::UNSAVED_SUFFIX)
                } else {
                    app.label()
                };
                return Some(Effect::Run {
                    mission: Box::new(app.mission.clone()),
                    label,
                });
            }
        }
        Msg::ToggleResults => match (&app.results.last, app.screen) {
            (Some(_), Screen::Editor) => app.screen = Screen::Results,
            (_, Screen::Results) => app.screen = Screen::Editor,
            (None, Screen::Editor) => app.error("no results yet: r runs the simulation"),
        },
        Msg::ScrollCommand(pages) => {
            // A page is the panel's smallest height less its borders; the drawing clamps.
            let c = &mut app.command;
            let from = i32::from(c.offset(app.selected).min(c.hidden.get()));
            let to = (from + 6 * pages).clamp(0, i32::from(c.hidden.get()));
            c.scroll = u16::try_from(to).unwrap_or(0);
            c.selected = app.selected;
        }
        Msg::ScrollResults(scroll) => {
            let n = app.results.last.as_ref().map_or(0, |r| r.rows.len());
            let t = &mut app.results.table;
            let page = t.page.get();
            t.scroll(scroll, n, page);
        }
        Msg::NextSort => {
            let t = &mut app.results.table;
            let sort = t.sort_when(t.fits.get()).next();
            t.sort = Some(sort);
            // The top of the new order: the worst satellite by the new figure.
            t.offset = 0;
            t.selected = t.selected.map(|_| 0);
            app.info(format!("results sorted: {}", sort.description()));
        }
        Msg::Export => {
            if app.results.last.is_none() {
                app.error("nothing to export yet: r runs the simulation");
            } else if app.exporting {
                app.error("an export is already being written");
            } else {
                app.open_prompt(PromptKind::ExportDir);
            }
        }
        Msg::Save => match app.path.clone() {
            Some(path) => return app.save(path, true),
            None => app.open_prompt(PromptKind::SaveAs),
        },
        Msg::SaveAs => app.open_prompt(PromptKind::SaveAs),
        Msg::Open => app.open_prompt(PromptKind::Open),
        Msg::TimelineRow { down } => app.select_timeline_row(down),
        Msg::TimelineEntry { next } => app.select_entry(next),
        Msg::AddEntry => app.add_entry(),
        Msg::EditEntry => app.open_prompt(PromptKind::Entry),
        Msg::MoveEntry { sign } => app.move_entry(sign),
        Msg::DeleteEntry => app.delete_entry(),
        Msg::AutoTimeline => app.auto_timeline(),
        Msg::EditLine(edit) => {
            if let Overlay::Prompt(p) = &mut app.overlay {
                p.edit(edit);
            }
        }
        Msg::Submit => {
            if let Overlay::Prompt(p) = app.overlay.clone() {
                app.overlay = Overlay::None;
                match app.submit(&p.kind, &p.text()) {
                    Ok(effect) => return effect,
                    Err(e) => {
                        // Keep the prompt (unless submitting opened a dialog) with the reason.
                        if app.overlay == Overlay::None {
                            app.overlay = Overlay::Prompt(Prompt {
                                error: Some(e),
                                ..p
                            });
                        }
                    }
                }
            }
        }
        Msg::Confirm => match std::mem::replace(&mut app.overlay, Overlay::None) {
            Overlay::Unsaved(pending) => {
                app.after_save = Some(pending);
                match app.path.clone() {
                    Some(path) => return app.save(path, true),
                    None => app.open_prompt(PromptKind::SaveAs),
                }
            }
            Overlay::Overwrite(path) => return app.save(path, true),
            Overlay::ExportOccupied { dir, .. } => return Some(app.export_into(dir, true)),
            other => app.overlay = other,
        },
        Msg::Discard => {
            if let Overlay::Unsaved(pending) = std::mem::replace(&mut app.overlay, Overlay::None) {
                return app.proceed(pending);
            }
        }
        Msg::AskOverwrite(path) => app.overlay = Overlay::Overwrite(path),
        Msg::Saved(Ok(path)) => {
            app.saved = app.mission.clone();
            app.info(format!("saved {}", path.display()));
            app.path = Some(path);
            if let Some(pending) = app.after_save.take() {
                return app.proceed(pending);
            }
        }
        Msg::Saved(Err(e)) => {
            app.after_save = None;
            app.error(format!("not saved: {e}"));
        }
        Msg::Opened(Ok((mission, path))) => {
            app.mission = *mission;
            app.saved = app.mission.clone();
            app.export_dir = crate::report::folder::default_for(Some(&path));
            app.path = Some(path.clone());
            app.undo.clear();
            app.redo.clear();
            app.selected = 0;
            app.screen = Screen::Editor;
            app.results.last = None;
            app.results.table = ResultsTable::default();
            app.preview_t_s = 0.0;
            app.remembered = Remembered::default();
            app.timeline.row = 0;
            app.timeline.entry = 0;
            app.refresh();
            app.geometry.fit_target = !app.target_is_far();
            app.info(format!("opened {}", path.display()));
        }
        Msg::Opened(Err(e)) => app.error(e),
        Msg::RunProgress { t_s } => {
            if let RunStatus::Running { t_s: t, .. } = &mut app.run {
                *t = t_s;
            }
        }
        Msg::RunFinished(result) => {
            app.run = RunStatus::Idle;
            match result {
                Ok(results) => {
                    app.info(if results.complete {
                        format!(
                            "simulated {} s in {:.2} s · e exports the PNG report · v switches views",
                            results.simulated_s, results.wall_s
                        )
                    } else {
                        format!(
                            "cancelled at t = {} s: the results cover that much",
                            results.simulated_s
                        )
                    });
                    app.results.last = Some(*results);
                    app.results.ran = app.results.starting.take().or(Some(app.mission.clone()));
                    // A new run starts at the top, in the order chosen for the last one.
                    app.results.table = ResultsTable {
                        sort: app.results.table.sort,
                        ..ResultsTable::default()
                    };
                    if !app.quit {
                        app.screen = Screen::Results;
                    }
                }
                Err(e) => app.error(format!("the run failed: {e}")),
            }
        }
        Msg::ExportOccupied { dir, other, fresh } => {
            app.exporting = false;
            app.message = None;
            app.overlay = Overlay::ExportOccupied { dir, other, fresh };
        }
        Msg::ExportFresh => {
            if let Overlay::ExportOccupied { fresh, .. } =
                std::mem::replace(&mut app.overlay, Overlay::None)
            {
                return Some(app.export_into(fresh, false));
            }
        }
        Msg::RecoveryFound(path) => app.overlay = Overlay::Recovery(path),
        Msg::RestoreRecovery => {
            if let Overlay::Recovery(path) = std::mem::replace(&mut app.overlay, Overlay::None) {
                return Some(Effect::ReadRecovery(path));
            }
        }
        Msg::DeleteRecovery => {
            if let Overlay::Recovery(path) = std::mem::replace(&mut app.overlay, Overlay::None) {
                return Some(Effect::DeleteRecovery(path));
            }
        }
        Msg::Recovered(Ok((mission, path))) => {
            let what = format!("restored the unsaved edits from {}", path.display());
            app.edit(&what, |m| *m = *mission);
            app.info(format!("{what} · s saves them · u undoes"));
        }
        Msg::Recovered(Err(e)) => app.error(format!("not restored: {e}")),
        Msg::RecoveryDeleted(Ok(path)) => app.info(format!("deleted {}", path.display())),
        Msg::RecoveryDeleted(Err(e)) => app.error(e),
        Msg::Exported(result) => {
            app.exporting = false;
            match result {
                Ok((dir, files)) => app.info(format!(
                    "exported {files} files into {} (report.md)",
                    dir.display()
                )),
                Err(e) => app.error(format!("export failed: {e}")),
            }
        }
    }
    None
}

fn cancel_run(app: &mut App) -> Option<Effect> {
    if let RunStatus::Running { cancelling, .. } = &mut app.run {
        *cancelling = true;
    }
    app.info("cancelling the run …");
    Some(Effect::CancelRun)
}
