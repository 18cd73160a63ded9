// File formats: round trips, exact headers, and one test per class of malformed data (the
// message must name the file, the line and the field).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/misalignment.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using namespace accelbench::study;
using ::testing::HasSubstr;

namespace {
fs::path dir_for(const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("fmt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string write(const fs::path& d, const std::string& name, const std::string& text) {
  const std::string p = (d / name).string();
  write_file_atomic(p, text);
  return p;
}
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
const std::string kHdr = std::string(kEurocHeader) + "\n";
}  // namespace

TEST(EurocFormat, RoundTripIsExact) {
  const fs::path d = dir_for("euroc");
  model::Readings r;
  for (int k = 0; k < 5; ++k) {
    r.t_ns.push_back(1'000'000'000 + k * 10'000'000);
    r.y_mps2.push_back(Vec3(0.1 * k + 1e-17, -9.80665 / 3.0, 1.0 / 7.0 * k));
  }
  std::vector<Vec3> w(5, Vec3(0.5, -0.25, 1.0 / 3.0));
  const std::string p = write(d, "imu.csv", euroc_csv(r, &w));
  EXPECT_EQ(read_file(p).substr(0, kHdr.size()), kHdr);
  const model::Readings back = read_euroc(p);
  ASSERT_EQ(back.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(back.t_ns[static_cast<std::size_t>(k)], r.t_ns[static_cast<std::size_t>(k)]);
    EXPECT_EQ(back.y_mps2[static_cast<std::size_t>(k)], r.y_mps2[static_cast<std::size_t>(k)]);  // bit-exact
  }
  EXPECT_DOUBLE_EQ(back.sample_rate_hz, 100.0);
  EXPECT_EQ(detect_data_format(p), DataFormat::euroc);
}

TEST(EurocFormat, UnitsG) {
  const fs::path d = dir_for("euroc_g");
  const std::string p = write(d, "imu.csv", kHdr + "0,0,0,0,0,0,1\n10000000,0,0,0,0.5,0,-1\n");
  ReadOptions o;
  o.unit_mps2 = unit_scale_mps2("g");
  const auto r = read_euroc(p, o);
  EXPECT_DOUBLE_EQ(r.y_mps2[1](0), 0.5 * units::kStandardGravity_mps2);
  EXPECT_THROW(unit_scale_mps2("furlong"), Error);
}

TEST(EurocFormat, MalformedLinesNameFileLineAndField) {
  const fs::path d = dir_for("euroc_bad");
  const std::string ok = "0,0,0,0,1,2,3\n";
  const std::string p1 = write(d, "nonnum.csv", kHdr + ok + "10000000,0,0,0,1,abc,3\n");
  EXPECT_THAT(error_of([&] { read_euroc(p1); }),
              HasSubstr("nonnum.csv:3: field 6 (a_RS_S_y [m s^-2]) is not a number: 'abc'"));
  const std::string p2 = write(d, "cols.csv", kHdr + ok + "10000000,0,0,0,1,2\n");
  EXPECT_THAT(error_of([&] { read_euroc(p2); }), HasSubstr("cols.csv:3: expected 7 comma-separated fields"));
  const std::string p3 = write(d, "order.csv", kHdr + "20000000,0,0,0,1,2,3\n10000000,0,0,0,1,2,3\n");
  EXPECT_THAT(error_of([&] { read_euroc(p3); }),
              HasSubstr("order.csv:3: timestamp 10000000 ns is not after the previous one"));
  const std::string p4 = write(d, "nan.csv", kHdr + ok + "10000000,0,0,0,nan,2,3\n");
  EXPECT_THAT(error_of([&] { read_euroc(p4); }),
              HasSubstr("nan.csv:3: field 5 (a_RS_S_x [m s^-2]) is not finite"));
  const std::string p5 = write(d, "ts.csv", kHdr + "1.5e9,0,0,0,1,2,3\n");
  EXPECT_THAT(error_of([&] { read_euroc(p5); }),
              HasSubstr("ts.csv:2: field 1 (#timestamp [ns]) is not an integer"));
  const std::string p6 = write(d, "empty.csv", kHdr);
  EXPECT_THAT(error_of([&] { read_euroc(p6); }), HasSubstr("no data rows"));
  EXPECT_THAT(error_of([&] { read_euroc((d / "missing.csv").string()); }), HasSubstr("missing.csv"));
}

TEST(EurocFormat, SkipFlagCountsSkippedLines) {
  const fs::path d = dir_for("euroc_skip");
  const std::string p =
      write(d, "s.csv", kHdr + "0,0,0,0,1,2,3\n5,0,0,0,x,2,3\n10,0,0,0,1,2\n0,0,0,0,1,2,3\n20,0,0,0,1,2,3\n");
  ReadOptions o;
  o.skip_bad_lines = true;
  ReadReport rep;
  const auto r = read_euroc(p, o, &rep);
  EXPECT_EQ(r.size(), 2u);
  EXPECT_EQ(rep.skipped, 3u);
  EXPECT_EQ(rep.data_lines, 5u);
  ASSERT_EQ(rep.first_skipped.size(), 3u);
  EXPECT_THAT(rep.first_skipped[0], HasSubstr("s.csv:3"));
}

TEST(ImuTkFormat, SpacesCommasCommentsAndErrors) {
  const fs::path d = dir_for("imutk");
  const std::string p =
      write(d, "a.txt", "# imu_tk\n0.00 0.1 0.2 9.8\n0.01,0.1,0.2,9.8\n% c\n0.02\t0.1  0.2 , 9.8\n");
  const auto r = read_imutk(p);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.t_ns[1], 10'000'000);
  EXPECT_DOUBLE_EQ(r.y_mps2[2](2), 9.8);
  EXPECT_EQ(detect_data_format(p), DataFormat::imutk);
  const std::string b1 = write(d, "b1.txt", "0 1 2 3\n0.01 1 2\n");
  EXPECT_THAT(error_of([&] { read_imutk(b1); }), HasSubstr("b1.txt:2: expected 4 fields"));
  const std::string b2 = write(d, "b2.txt", "0 1 2 3\n0.01 1 zz 3\n");
  EXPECT_THAT(error_of([&] { read_imutk(b2); }), HasSubstr("b2.txt:2: field 3 (ay) is not a number: 'zz'"));
  const std::string b3 = write(d, "b3.txt", "0 1 2 3\n0 1 2 3\n");
  EXPECT_THAT(error_of([&] { read_imutk(b3); }),
              HasSubstr("b3.txt:2: time 0 s is not after the previous one"));
  EXPECT_THAT(error_of([&] { read_readings(p, DataFormat::table); }), HasSubstr("not a time series"));
}

TEST(PoseTableFormat, PaperCaseOneInG) {
  const fs::path d = dir_for("table");
  const std::string p =
      write(d, "case1.csv", "gx,gy,gz,x,y,z\n0,0,1,0,0,0.930700255\n0,0,-1,0,0,-1.081450567\n");
  ReadOptions o;
  o.unit_mps2 = units::kStandardGravity_mps2;
  const PoseTable t = read_pose_table(p, o);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_FALSE(t.has_sd);
  EXPECT_FALSE(t.has_samples);
  EXPECT_DOUBLE_EQ(t.mean_mps2[0](2), 0.930700255 * units::kStandardGravity_mps2);
  EXPECT_EQ(t.up_B[1], Vec3(0, 0, -1));
  EXPECT_EQ(detect_data_format(p), DataFormat::table);
  const auto obs = observations_of(t);
  ASSERT_TRUE(obs[0].up_B.has_value());
}

TEST(PoseTableFormat, OptionalColumnsWhitespaceAndErrors) {
  const fs::path d = dir_for("table2");
  const std::string p = write(d, "t.txt", "gz gy gx z y x n sd_x sd_y sd_z\n1 0 0 9.8 0 0 500 0.1 0.1 0.1\n");
  const PoseTable t = read_pose_table(p);
  EXPECT_TRUE(t.has_sd);
  EXPECT_EQ(t.samples[0], 500.0);
  EXPECT_EQ(t.up_B[0], Vec3(0, 0, 1));
  EXPECT_DOUBLE_EQ(t.mean_mps2[0](2), 9.8);
  const std::string b1 = write(d, "b1.csv", "gx,gy,gz,x,y,z,sd_xx,sd_y,sd_z\n");
  EXPECT_THAT(error_of([&] { read_pose_table(b1); }), HasSubstr("b1.csv:1: unknown column 'sd_xx'"));
  EXPECT_THAT(error_of([&] { read_pose_table(b1); }), HasSubstr("did you mean 'sd_x'?"));
  const std::string b2 = write(d, "b2.csv", "gx,gy,x,y,z\n");
  EXPECT_THAT(error_of([&] { read_pose_table(b2); }), HasSubstr("lacks column 'gz'"));
  const std::string b3 = write(d, "b3.csv", "gx,gy,gz,x,y,z\n0,0,0.5,1,2,3\n");
  EXPECT_THAT(error_of([&] { read_pose_table(b3); }),
              HasSubstr("b3.csv:2: gx,gy,gz = (0, 0, 0.5) is not a unit vector"));
  const std::string b4 = write(d, "b4.csv", "gx,gy,gz,x,y,z\n0,0,1,1,2\n");
  EXPECT_THAT(error_of([&] { read_pose_table(b4); }), HasSubstr("b4.csv:2: expected 6 fields"));
  const std::string b5 = write(d, "b5.csv", "gx,gy,gz,x,y,z,n\n0,0,1,1,2,3,-4\n");
  EXPECT_THAT(error_of([&] { read_pose_table(b5); }), HasSubstr("b5.csv:2: field n"));
}

TEST(TruthFormat, HeaderExactAndRoundTrip) {
  const fs::path d = dir_for("truth");
  sim::Trajectory t;
  t.motion.t0_ns = 0;
  t.motion.dt_ns = 1'000'000;
  for (int k = 0; k < 4; ++k) {
    t.motion.f_B_mps2.push_back(Vec3(0, 0.1 * k, 9.8));
    t.motion.omega_B_radps.push_back(Vec3(0.01 * k, 0, 0));
    t.motion.alpha_B_radps2.push_back(Vec3(0, 0, 0.5));
    t.q_WB.push_back(Quat(Eigen::AngleAxisd(0.1 * k, Vec3::UnitX())));
    t.pose.push_back(k < 2 ? 0 : -1);
    t.is_static.push_back(k < 2);
  }
  model::TemperatureProfile tp;
  tp.kind = model::TemperatureProfile::Kind::ramp;
  tp.start_c = 20;
  tp.ramp_c_per_s = 1000.0;  // 1 °C per ms step
  const std::string text = truth_csv(t, tp);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t_ns,qw,qx,qy,qz,wx,wy,wz,alpha_x,alpha_y,alpha_z,f_x,f_y,f_z,temperature_c,pose,static");
  const std::string p = write(d, "truth.csv", text);
  const TruthTable back = read_truth_csv(p);
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back.t_ns[3], 3'000'000);
  EXPECT_EQ(back.f_B_mps2[2], Vec3(0, 0.2, 9.8));
  EXPECT_EQ(back.pose[3], -1);
  EXPECT_EQ(back.is_static[1], 1);
  EXPECT_TRUE(back.q_WB[3].isApprox(t.q_WB[3], 1e-15));
  EXPECT_EQ(back.nearest(2'400'000), 2u);
  EXPECT_NE(text.find(",23,-1,0\n"), std::string::npos) << text;  // ramp: 20 + 3 °C at the 4th row
  const std::string bad =
      write(d, "bad.csv", text.substr(0, text.find('\n')) + "\n0,1,0,0,0,0,0,0,0,0,0,0,0,x,25,0,1\n");
  EXPECT_THAT(error_of([&] { read_truth_csv(bad); }), HasSubstr("bad.csv:2: field f_z"));
}

TEST(ScheduleFormat, RoundTrip) {
  const fs::path d = dir_for("sched");
  sim::NominalSchedule n;
  n.poses.push_back({Vec3(0, 0, 1), Quat::Identity(), 2'000'000'000, 7'000'000'000});
  n.poses.push_back({Vec3(0, 0, -1), Quat(0, 1, 0, 0), 9'000'000'000, 14'000'000'000});
  const std::string p = write(d, "schedule.csv", schedule_csv(n));
  const auto w = read_schedule_csv(p);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].up_B, Vec3(0, 0, -1));
  EXPECT_EQ(w[1].start_ns, 9'000'000'000);
  EXPECT_EQ(w[0].end_ns, 7'000'000'000);
  const std::string bad = write(d, "bad.csv", std::string(kScheduleHeader) + "\n0,0,0,2,1,0,0,0,0,10\n");
  EXPECT_THAT(error_of([&] { read_schedule_csv(bad); }), HasSubstr("bad.csv:2"));
}

TEST(InjectedFormat, RoundTripWithTurnOnBiasAndMounting) {
  const fs::path d = dir_for("inj");
  const Scenario sc = load_scenario_text(R"(name: inj
schedule: {preset: six_position}
mounting: {rotvec_deg: [1, 2, 3]}
sensor: {bias_mg: [10, 20, 30], scale_ppm: [1000, 2000, 3000], misalignment_deg: [1, 2, 3, 4, 5, 6]}
)",
                                         "inj.yaml");
  const Vec3 turn_on(0.01, -0.02, 0.03);
  const std::string p = write(d, "injected.yaml", injected_yaml(sc, sc.sensor, turn_on, 7));
  const InjectedTruth t = read_injected_yaml(p);
  const model::LinearCalibration lin = model::linear_part(sc.sensor.det);
  EXPECT_EQ(t.trial, 7u);
  EXPECT_EQ(t.scenario, "inj");
  EXPECT_TRUE(t.linear.M.isApprox(lin.M, 1e-15));
  EXPECT_TRUE(t.linear.b_mps2.isApprox(lin.b_mps2 + turn_on, 1e-15));
  EXPECT_NEAR(t.intrinsic.gain(2), 1.003, 1e-12);
  ASSERT_TRUE(t.noise_density_mps2_rthz.has_value());
  EXPECT_TRUE(t.noise_density_mps2_rthz->isApprox(sc.sensor.noise.noise_density_mps2_rthz, 1e-15));
  ASSERT_TRUE(t.bias_instability_tau_s.has_value());
  EXPECT_EQ(*t.bias_instability_tau_s, sc.sensor.noise.bias_instability_tau_s);
}

namespace {
calib::Estimate fake_linear_estimate() {
  calib::Estimate e;
  e.method = "known_pose";
  const auto& n = model::linear_names();
  e.names.assign(n.begin(), n.end());
  model::LinearCalibration c;
  c.M << 1.01, 0.02, -0.01, 0.005, 0.99, 0.03, 0.01, -0.02, 1.02;
  c.b_mps2 = Vec3(0.1, -0.2, 0.3);
  e.values = model::to_vector(c);
  e.covariance = Eigen::MatrixXd::Identity(12, 12) * 1e-6;
  e.covariance(9, 9) = 4e-6;
  e.linear = c;
  calib::StaticInterval iv;
  iv.start_ns = 1'000'000'000;
  iv.end_ns = 2'000'000'000;
  iv.samples = 101;
  iv.mean_mps2 = Vec3(0, 0, 9.8);
  iv.sd_mps2 = Vec3(0.1, 0.1, 0.1);
  e.intervals = {iv};
  e.residual_rms_mps2 = 0.01;
  return e;
}
}  // namespace

TEST(ResultFormat, KnownPoseShapeAndReadBack) {
  const fs::path d = dir_for("result");
  const calib::Estimate e = fake_linear_estimate();
  const nlohmann::json j = result_json(e, {"data.csv", "euroc", "g", 100.0, 9.80665});
  EXPECT_EQ(j["method"], "known_pose");
  EXPECT_EQ(j["units"]["bias"], "m/s^2");
  EXPECT_DOUBLE_EQ(j["parameters"]["M"][1][2].get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(j["parameters"]["bias"][2].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(j["std_errors"]["bias"][0].get<double>(), 2e-3);
  EXPECT_EQ(j["covariance"]["order"][0], "M00");
  EXPECT_EQ(j["covariance"]["order"][11], "b2");
  EXPECT_EQ(j["covariance"]["matrix"].size(), 12u);
  EXPECT_DOUBLE_EQ(j["intervals"][0]["start_s"].get<double>(), 1.0);
  EXPECT_EQ(j["intervals"][0]["samples"], 101);
  EXPECT_EQ(j["observability"]["ok"], true);
  EXPECT_TRUE(j["observability"]["undetermined"].is_array());
  EXPECT_EQ(j["source"]["input_units"], "g");
  EXPECT_TRUE(j.contains("accelbench_version"));
  EXPECT_NEAR(j["intrinsic"]["gain"][0].get<double>(), e.linear->M.row(0).norm(), 1e-15);
  const std::string p = write(d, "known_pose.json", j.dump(2));
  const CalibrationFile f = read_result_json(p);
  EXPECT_EQ(f.method, "known_pose");
  EXPECT_TRUE(f.linear.M.isApprox(e.linear->M, 0.0));
  const std::string bad = write(d, "bad.json", "{\"method\": \"two_point\", \"parameters\": {}}");
  EXPECT_THAT(error_of([&] { read_result_json(bad); }), HasSubstr("no triad correction"));
  const std::string junk = write(d, "junk.json", "{not json");
  EXPECT_THAT(error_of([&] { read_result_json(junk); }), HasSubstr("junk.json"));
}

TEST(ResultFormat, TwoPointFlatAndKalibrFragment) {
  calib::Estimate e;
  e.method = "two_point";
  e.names = {"k", "b"};
  e.values = Eigen::Vector2d(1.006075411, -0.075375156 * 9.80665);
  e.covariance = Eigen::Matrix2d::Identity() * 1e-8;
  const nlohmann::json j = result_json(e);
  EXPECT_DOUBLE_EQ(j["parameters"]["k"].get<double>(), 1.006075411);
  EXPECT_DOUBLE_EQ(j["std_errors"]["b"].get<double>(), 1e-4);
  EXPECT_FALSE(j.contains("linear"));
  EXPECT_THROW(kalibr_imu_yaml(e, 100), Error);

  const calib::Estimate lin = fake_linear_estimate();
  const std::string y = kalibr_imu_yaml(lin, 100.0);
  EXPECT_THAT(y, HasSubstr("model: scale-misalignment"));
  EXPECT_THAT(y, HasSubstr("accelerometer_noise_density: 0.01"));  // sd 0.1 / sqrt(100)
  const model::KalibrForm k = model::kalibr_of(lin.linear->M);
  EXPECT_TRUE((k.M_k * k.C_i_b).isApprox(lin.linear->M, 1e-12));
}

TEST(ResultFormat, KalibrFragmentEveryLine) {
  // Every line of the fragment: comments start with '#', and the YAML is exactly imu0 with
  // model, rostopic, update_rate, accelerometer_noise_density and accelerometers {M, C_i_b,
  // bias}, nothing else (no accelerometer_random_walk: not estimated). The numbers read back
  // to the estimate: M lower-triangular, C_i_b a rotation, M C_i_b = accelbench's M, bias = b,
  // noise density = mean interval sd / √rate. Caught when broken: M and C_i_b swapped, M_k
  // written transposed (upper-triangular), the noise density divided by the rate instead of its
  // root, the sd of only the first axis or interval used, a 0 written for the random walk.
  calib::Estimate e = fake_linear_estimate();
  e.linear->M << 1.01, 0.02, -0.01, 0.005, 0.99, 0.03, 0.01, -0.02, 1.02;
  calib::StaticInterval iv2 = e.intervals[0];
  iv2.sd_mps2 = Vec3(0.2, 0.3, 0.4);
  e.intervals.push_back(iv2);
  const std::string text = kalibr_imu_yaml(e, 200.0);
  std::istringstream lines(text);
  std::string line;
  int comments = 0, keys = 0;
  bool in_yaml = false;
  while (std::getline(lines, line)) {
    ASSERT_FALSE(line.empty()) << "blank line in the fragment";
    if (line[0] == '#') {
      EXPECT_FALSE(in_yaml) << "comment after the YAML started: " << line;
      ++comments;
      continue;
    }
    in_yaml = true;
    ++keys;
  }
  EXPECT_GE(comments, 4);
  EXPECT_EQ(keys, 9)
      << text;  // imu0, model, rostopic, update_rate, noise density, accelerometers, M, C_i_b, bias
  const YAML::Node root = YAML::Load(text);
  ASSERT_TRUE(root.IsMap());
  EXPECT_EQ(root.size(), 1u);
  const YAML::Node imu = root["imu0"];
  ASSERT_TRUE(imu.IsMap());
  std::vector<std::string> imu_keys, acc_keys;
  for (const auto& kv : imu) imu_keys.push_back(kv.first.as<std::string>());
  EXPECT_EQ(imu_keys, (std::vector<std::string>{"model", "rostopic", "update_rate",
                                                "accelerometer_noise_density", "accelerometers"}));
  for (const auto& kv : imu["accelerometers"]) acc_keys.push_back(kv.first.as<std::string>());
  EXPECT_EQ(acc_keys, (std::vector<std::string>{"M", "C_i_b", "bias"}));
  EXPECT_EQ(imu["model"].as<std::string>(), "scale-misalignment");
  EXPECT_EQ(imu["rostopic"].as<std::string>(), "/imu0");
  EXPECT_EQ(imu["update_rate"].as<double>(), 200.0);
  const double sd_mean = (0.1 * 3 + 0.2 + 0.3 + 0.4) / 6;
  EXPECT_DOUBLE_EQ(imu["accelerometer_noise_density"].as<double>(), sd_mean / std::sqrt(200.0));
  const auto mat = [](const YAML::Node& n) {
    Mat3 m;
    EXPECT_EQ(n.size(), 3u);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = n[r][c].as<double>();
    return m;
  };
  const Mat3 Mk = mat(imu["accelerometers"]["M"]), C = mat(imu["accelerometers"]["C_i_b"]);
  EXPECT_EQ(Mk(0, 1), 0.0);
  EXPECT_EQ(Mk(0, 2), 0.0);
  EXPECT_EQ(Mk(1, 2), 0.0);
  EXPECT_LT((C * C.transpose() - Mat3::Identity()).norm(), 1e-12);
  EXPECT_NEAR(C.determinant(), 1.0, 1e-12);
  EXPECT_LT((Mk * C - e.linear->M).norm(), 1e-12);
  const YAML::Node b = imu["accelerometers"]["bias"];
  ASSERT_EQ(b.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(b[i].as<double>(), e.linear->b_mps2[i]);
  EXPECT_EQ(text.find("random_walk:"), std::string::npos);
}

TEST(ResultFormat, InjectedValuesMatchParameterNames) {
  InjectedTruth t;
  t.linear.M << 1.01, 0.02, 0.0, 0.0, 0.99, 0.0, 0.05, 0.0, 1.02;
  t.linear.b_mps2 = Vec3(0.1, 0.2, 0.3);
  t.intrinsic = model::intrinsic_of(t.linear);
  calib::Estimate e = fake_linear_estimate();
  const auto v = injected_values(t, e);
  EXPECT_DOUBLE_EQ(*v[1], 0.02);
  EXPECT_DOUBLE_EQ(*v[11], 0.3);
  calib::Estimate tp;
  tp.names = {"k", "b"};
  tp.notes = {"axis 2: k = (m+ - m-)/(2g), b = ..."};
  const auto v2 = injected_values(t, tp);
  EXPECT_DOUBLE_EQ(*v2[0], 1.02);
  EXPECT_DOUBLE_EQ(*v2[1], 0.3);
  calib::Estimate pf;
  pf.names = {"k_x", "b_x", "alpha_x", "k_z", "b_z", "alpha_z"};
  const auto v3 = injected_values(t, pf);
  EXPECT_DOUBLE_EQ(*v3[0], std::hypot(1.01, 0.0));
  EXPECT_DOUBLE_EQ(*v3[5], std::atan2(0.05, 1.02));
  calib::Estimate unknown;
  unknown.names = {"mystery"};
  EXPECT_FALSE(injected_values(t, unknown)[0].has_value());
  // The noise method's parameters, from injected.yaml's noise section; unknown without one.
  calib::Estimate noise;
  noise.method = "noise";
  noise.names = {"N_y", "B_z", "tau_z", "K_x"};
  EXPECT_FALSE(injected_values(t, noise)[0].has_value());
  t.noise_density_mps2_rthz = Vec3(1e-3, 2e-3, 3e-3);
  t.bias_instability_mps2 = Vec3(4e-4, 5e-4, 6e-4);
  t.bias_instability_tau_s = Vec3(7, 8, 9);
  t.random_walk_mps3_rthz = Vec3(1e-5, 2e-5, 3e-5);
  const auto vn = injected_values(t, noise);
  EXPECT_DOUBLE_EQ(*vn[0], 2e-3);
  EXPECT_DOUBLE_EQ(*vn[1], 6e-4);
  EXPECT_DOUBLE_EQ(*vn[2], 9.0);
  EXPECT_DOUBLE_EQ(*vn[3], 1e-5);
}
