#pragma once
// The section readers of the scenario loader, in the order load_scenario calls them: each
// reads one top-level section through the schema (schema.hpp) into the typed Scenario and
// writes it, in the file's units with defaults filled in, to out.
#include <yaml-cpp/yaml.h>

#include "accelbench/study/scenario/scenario.hpp"
#include "schema.hpp"

namespace accelbench::study::sections {

using schema::json;
using schema::LoadContext;

/// rig: type, physics rate, controller, payload.
void read_rig(const LoadContext& ctx, const YAML::Node& node, json& out, sim::RigConfig& rig);
/// mounting: lever arm, and C_SB from rotvec_deg or rpy_deg.
void read_mounting(const LoadContext& ctx, const YAML::Node& node, json& out, sim::RigConfig& rig,
                   model::Deterministic& det);
/// schedule (required): a preset or explicit poses, timing, spins.
void read_schedule(const LoadContext& ctx, const YAML::Node& node, json& out, sim::ScheduleSpec& s);
/// sensor: acquisition, deterministic defects in one misalignment form, noise, temperature.
void read_sensor(const LoadContext& ctx, const YAML::Node& node, json& out, model::SensorParams& sp,
                 const sim::RigConfig& rig);
/// calibration: external estimators, methods, detector (checked against the schedule's dwell).
void read_calibration(const LoadContext& ctx, const YAML::Node& node, json& out, CalibrationConfig& c,
                      const sim::ScheduleSpec& s);
/// montecarlo: trial count and per-trial draws of sensor parameters.
void read_montecarlo(const LoadContext& ctx, const YAML::Node& node, json& out, MonteCarloConfig& mc);

}  // namespace accelbench::study::sections
