// Sensor data in: the row parser shared by files and live streams, the SmartRock study 2021's eq. 1 voltage-to-stress
// calibration, the Butterworth low-pass (causal and zero-phase) and the measurement-noise estimate for the Kalman R.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "pavedem/analysis/sensor_file.hpp"
#include "pavedem/analysis/signal.hpp"
#include "pavedem/core/types.hpp"

using namespace pavedem;
using namespace pavedem::analysis;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("pavedem_test_sensor_input_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The SmartRock study 2021's Table 1, sensor R1 and R2, with a gauge area of 1e-4 m^2 and a default temperature of
/// 25 degC.
const char* kCal =
    "area_m2 = 1e-4\n"
    "default_temperature_c = 25.0\n"
    "[sensors.R1]\n"
    "x = { a = -0.04771, b = 0.09367, c = -0.7178, u0 = 2.28 }\n"
    "y = { a = -0.05377, b = 0.127, c = -1.137, u0 = 2.3 }\n"
    "z = { a = -0.06123, b = 0.06668, c = -0.6924, u0 = 2.38 }\n"
    "[sensors.R2]\n"
    "x = { a = -0.044, b = -0.06509, c = 0.04185, u0 = 2.32 }\n"
    "y = { a = -0.05006, b = -0.06509, c = -0.08448, u0 = 1.86 }\n"
    "z = { a = -0.05262, b = -0.02223, c = -0.3959, u0 = 2.04 }\n";

/// Amplitude of the steady part of y (the middle half), by projection on sin and cos of frequency f.
void sine_fit(const std::vector<double>& y, double f, double fs, double& amp, double& phase) {
  double s = 0.0, c = 0.0;
  const std::size_t n = y.size(), k0 = n / 4, k1 = 3 * n / 4;
  for (std::size_t k = k0; k < k1; ++k) {
    const double w = 2.0 * kPi * f * static_cast<double>(k) / fs;
    s += y[k] * std::sin(w), c += y[k] * std::cos(w);
  }
  s *= 2.0 / static_cast<double>(k1 - k0), c *= 2.0 / static_cast<double>(k1 - k0);
  amp = std::hypot(s, c);
  phase = std::atan2(c, s);  // y = amp sin(w t + phase)
}

std::vector<double> sine(std::size_t n, double f, double fs) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = std::sin(2.0 * kPi * f * static_cast<double>(k) / fs);
  return x;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Row parser

TEST(SensorRowParser, MissingColumnsAreAnInputErrorNamingThem) {
  const std::string e1 = error_of([] { SensorRowParser("sensor,angle_x_deg,angle_y_deg,angle_z_deg", "live"); });
  EXPECT_TRUE(has(e1, "live: missing column 'time'")) << e1;
  const std::string e2 = error_of([] { SensorRowParser("time,angle_x_deg,angle_z_deg,qw,qx", "f.csv:3"); });
  EXPECT_TRUE(has(e2, "f.csv:3: missing column 'angle_y_deg'")) << e2;
  EXPECT_EQ(error_of([] { SensorRowParser("time,qw,qx,qy,qz", "q"); }), "(no error)");
}

TEST(SensorRowParser, BadCellsGiveTheReasonAndColumn) {
  SensorRowParser p("time,sensor,angle_x_deg,angle_y_deg,angle_z_deg,omega_x,omega_y,omega_z", "s");
  SensorRow r;
  EXPECT_EQ(p.parse("0.0,A,1,2,3,0,0,0", r), "");
  EXPECT_EQ(p.parse("0.1,A,1,x2,3,0,0,0", r), "column 'angle_y_deg': 'x2' is not a number");
  EXPECT_EQ(p.parse("abc,A,1,2,3,0,0,0", r), "column 'time': 'abc' is not a number");
  EXPECT_EQ(p.parse("0.1,A,1,2,3", r), "5 cells where the header has 8");
  EXPECT_EQ(p.parse("0.1,,1,2,3,0,0,0", r), "column 'sensor' is empty");
  // An optional cell that is not a number is kept as missing, with a note.
  EXPECT_EQ(p.parse("0.1,A,1,2,3,0,nan?,0", r), "");
  ASSERT_EQ(p.notes().size(), 1u);
  EXPECT_EQ(p.notes()[0], "column 'omega_y': 'nan?' is not a number; kept as missing");
  EXPECT_TRUE(r.has_omega);
  EXPECT_TRUE(std::isnan(r.omega[1]));
  EXPECT_FALSE(r.has_acc || r.has_stress || r.has_temperature);
  EXPECT_EQ(r.sensor, "A");
  EXPECT_DOUBLE_EQ(r.time, 0.1);
}

TEST(SensorRowParser, OutOfOrderRowsAreRejectedPerSensor) {
  SensorRowParser p("time,sensor,angle_x_deg,angle_y_deg,angle_z_deg", "s");
  SensorRow r;
  EXPECT_EQ(p.parse("1.0,A,0,0,0", r, 2), "");
  EXPECT_EQ(p.parse("0.5,B,0,0,0", r, 3), "");  // another sensor: its own clock
  EXPECT_EQ(p.parse("1.0,A,0,0,0", r, 4),
            "column 'time': 1.0 repeats the previous time 1 of sensor A (row 2); out of order");
  EXPECT_EQ(p.parse("0.9,A,0,0,0", r),
            "column 'time': 0.9 is before the previous time 1 of sensor A (row 2); out of order");
  EXPECT_EQ(p.parse("1.1,A,0,0,0", r, 6), "");
  EXPECT_EQ(p.parse("1.05,A,0,0,0", r),
            "column 'time': 1.05 is before the previous time 1.1 of sensor A (row 6); out of order");
  p.reset();
  EXPECT_EQ(p.parse("0.0,A,0,0,0", r), "");
}

TEST(SensorRowParser, QuaternionAnglesAreUnwrappedAcross180) {
  // Yaw 170, 179, 189 (= -171 from atan2), 199, then back to 175 and on to -200 (= 160 wrapped) ... per sensor.
  SensorRowParser p("time,sensor,qw,qx,qy,qz", "q");
  ASSERT_TRUE(p.from_quaternion());
  auto line = [](double t, const char* s, double yaw_deg) {
    const Quat q(Eigen::AngleAxisd(yaw_deg * kPi / 180.0, Vec3::UnitZ()) *
                 Eigen::AngleAxisd(5.0 * kPi / 180.0, Vec3::UnitX()));
    return fmt::format("{},{},{:.17g},{:.17g},{:.17g},{:.17g}", t, s, q.w(), q.x(), q.y(), q.z());
  };
  SensorRow r;
  const std::vector<double> yaw{170, 179, 189, 199, 175, 90, -10, -100, -181, -200};
  for (std::size_t k = 0; k < yaw.size(); ++k) {
    ASSERT_EQ(p.parse(line(0.1 * static_cast<double>(k), "A", yaw[k]), r), "");
    EXPECT_NEAR(r.angle[2], yaw[k], 1e-9) << k;
    EXPECT_NEAR(r.angle[0], 5.0, 1e-9);
    EXPECT_NEAR(r.angle[1], 0.0, 1e-9);
    // Sensor B, always at 189: its first row is taken as atan2 gives it (-171), not against sensor A.
    ASSERT_EQ(p.parse(line(0.1 * static_cast<double>(k), "B", 189.0), r), "");
    EXPECT_NEAR(r.angle[2], -171.0, 1e-9);
  }
  // A rejected row does not move the reference: 3 turns further in one row is still unwrapped against -200.
  EXPECT_NE(p.parse(line(0.0, "A", 0.0), r), "");
  ASSERT_EQ(p.parse(line(5.0, "A", -215.0), r), "");
  EXPECT_NEAR(r.angle[2], -215.0, 1e-9);
}

TEST(SensorRowParser, AngleColumnsAreUnwrappedToo) {
  SensorRowParser p("time,angle_x_deg,angle_y_deg,angle_z_deg", "s");
  SensorRow r;
  ASSERT_EQ(p.parse("0,179,0,-179", r), "");
  ASSERT_EQ(p.parse("0.01,-179,0,179", r), "");
  EXPECT_DOUBLE_EQ(r.angle[0], 181.0);
  EXPECT_DOUBLE_EQ(r.angle[2], -181.0);
  EXPECT_EQ(r.sensor, "1");
  EXPECT_FALSE(p.from_quaternion());
}

TEST(SensorRowParser, VoltagesNeedACalibrationAndATemperature) {
  const std::string e =
      error_of([] { SensorRowParser("time,angle_x_deg,angle_y_deg,angle_z_deg,u_x,u_y,u_z", "lab.csv:1"); });
  EXPECT_TRUE(has(e, "lab.csv:1: columns 'u_x', 'u_y', 'u_z' hold strain-gauge voltages, but no stress calibration"))
      << e;
  // Stress columns take precedence: no calibration needed.
  EXPECT_EQ(error_of([] {
              SensorRowParser(
                  "time,angle_x_deg,angle_y_deg,angle_z_deg,u_x,u_y,u_z,stress_x_kpa,stress_y_kpa,"
                  "stress_z_kpa",
                  "lab.csv:1");
            }),
            "(no error)");
  StressCalibration cal = StressCalibration::load(write_temp("cal_notemp.toml", kCal));
  cal.default_temperature_c.reset();
  const std::string e2 =
      error_of([&] { SensorRowParser("time,angle_x_deg,angle_y_deg,angle_z_deg,u_x,u_y,u_z", "lab.csv:1", &cal); });
  EXPECT_TRUE(has(e2, "no temperature_c column and the stress calibration")) << e2;
  EXPECT_TRUE(has(e2, "default_temperature_c")) << e2;
  EXPECT_EQ(error_of([&] {
              SensorRowParser("time,angle_x_deg,angle_y_deg,angle_z_deg,u_x,u_y,u_z,temperature_c", "l", &cal);
            }),
            "(no error)");
}

// ---------------------------------------------------------------------------------------------------------------
// Stress calibration, the SmartRock study 2021's eq. 1

TEST(SensorStress, VoltageConversionMatchesAHandComputationWithTable1) {
  const StressCalibration cal = StressCalibration::load(write_temp("cal.toml", kCal));
  // R1, axis x (Table 1: a = -0.04771, b = 0.09367, c = -0.7178, U0 = 2.28), U = 2.5 V, T = 25 degC, A = 1e-4 m^2:
  // ln 25 = 3.2188758; b ln T = 0.3015121; U - U0 - b ln T - c = 0.22 - 0.3015121 + 0.7178 = 0.6362879;
  // a A = -4.771e-6; f = 0.6362879 / -4.771e-6 = -133365.73 kPa.
  const auto f = cal.stress_kpa("R1", {2.5, 2.3, 2.38}, 25.0);
  EXPECT_NEAR(f[0], -133365.73076600206, 1e-6);
  // Axis y at its U0 (2.3): f = -(b ln T + c) / (a A) = -(0.127 * 3.2188758 - 1.137) / (-0.05377e-4).
  EXPECT_NEAR(f[1], -(0.127 * std::log(25.0) - 1.137) / (-0.05377e-4), 1e-6);
  EXPECT_NEAR(f[2], -(0.06668 * std::log(25.0) - 0.6924) / (-0.06123e-4), 1e-6);
  // R2, axis y (a = -0.05006, b = -0.06509, c = -0.08448, U0 = 1.86), U = 1.7 V at 25 and 165 degC.
  EXPECT_NEAR(cal.stress_kpa("R2", {2.32, 1.7, 2.04}, 25.0)[1], -26767.204842323412, 1e-6);
  EXPECT_NEAR(cal.stress_kpa("R2", {2.32, 1.7, 2.04}, 165.0)[1], -51303.63381865534, 1e-6);
  // T <= 0 has no logarithm: NaN, and an unknown sensor is an error naming it.
  EXPECT_TRUE(std::isnan(cal.stress_kpa("R1", {2.5, 2.5, 2.5}, 0.0)[0]));
  EXPECT_TRUE(has(error_of([&] { cal.stress_kpa("R9", {0, 0, 0}, 25.0); }), "no calibration for sensor 'R9'"));
}

TEST(SensorStress, ShippedTable1FileLoads) {
  const StressCalibration cal =
      StressCalibration::load(std::string(PAVEDEM_SOURCE_DIR) + "/examples/sensors/smartrock2021_table1.toml");
  ASSERT_EQ(cal.sensors.size(), 3u);
  const SensorGauge& r3 = cal.sensors.at("R3");
  EXPECT_DOUBLE_EQ(r3.axis[0].a, -0.05348);
  EXPECT_DOUBLE_EQ(r3.axis[1].b, -0.02064);
  EXPECT_DOUBLE_EQ(r3.axis[2].c, -0.4239);
  EXPECT_DOUBLE_EQ(r3.axis[2].u0, 2.0);
  EXPECT_DOUBLE_EQ(cal.sensors.at("R2").axis[0].c, 0.04185);
  EXPECT_DOUBLE_EQ(cal.sensors.at("R1").axis[1].u0, 2.3);
  EXPECT_DOUBLE_EQ(r3.area_m2, 1.0);  // the shipped file's stand-in: the SmartRock study 2021 gives no area
  ASSERT_TRUE(cal.default_temperature_c);
}

TEST(SensorStress, BadCalibrationFilesNameFileLineAndKey) {
  auto err = [](const std::string& name, const std::string& text) {
    const std::string p = write_temp(name, text);
    return std::make_pair(p, error_of([&] { StressCalibration::load(p); }));
  };
  {
    const auto [p, e] = err("cal_missing_b.toml",
                            "area_m2 = 1e-4\n[sensors.R1]\nx = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\n"
                            "y = { a = -0.04, c = 0, u0 = 2 }\nz = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\n");
    EXPECT_TRUE(has(e, p + ":4: key 'sensors.R1.y.b': missing")) << e;
  }
  {
    const auto [p, e] = err("cal_zero_a.toml",
                            "area_m2 = 1e-4\n[sensors.R1]\nx = { a = 0, b = 0.1, c = 0, u0 = 2 }\n"
                            "y = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\nz = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\n");
    EXPECT_TRUE(has(e, p + ":3: key 'sensors.R1.x.a': must not be 0")) << e;
  }
  {
    const auto [p, e] = err("cal_area.toml",
                            "area_m2 = -1\ndefault_temperature_c = 'hot'\n[sensors.R1]\n"
                            "x = { a = -0.04, b = 0.1, c = 0, u0 = 2, U0 = 3 }\n");
    EXPECT_TRUE(has(e, p + ":1: key 'area_m2': expected a number > 0, got -1")) << e;
    EXPECT_TRUE(has(e, p + ":2: key 'default_temperature_c': expected a number > 0, got a string")) << e;
    EXPECT_TRUE(has(e, p + ":4: key 'sensors.R1.x.U0': unknown key (did you mean 'u0'?)")) << e;
    EXPECT_TRUE(has(e, "key 'sensors.R1.y': missing")) << e;
    EXPECT_TRUE(has(e, "key 'sensors.R1.z': missing")) << e;
  }
  {
    const auto [p, e] = err("cal_noarea.toml",
                            "[sensors.R1]\nx = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\n"
                            "y = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\nz = { a = -0.04, b = 0.1, c = 0, u0 = 2 }\n");
    EXPECT_TRUE(has(e, p + ":1: key 'sensors.R1.area_m2': missing, and no top-level area_m2")) << e;
  }
  {
    const auto [p, e] = err("cal_syntax.toml", "area_m2 = 1e-4\n[sensors.R1\n");
    EXPECT_TRUE(has(e, p + ":2: ")) << e;
  }
  {
    const auto [p, e] = err("cal_nosensors.toml", "area_m2 = 1e-4\nsensor = 1\n");
    EXPECT_TRUE(has(e, "key 'sensors': missing")) << e;
    EXPECT_TRUE(has(e, p + ":2: key 'sensor': unknown key (did you mean 'sensors'?)")) << e;
  }
  EXPECT_TRUE(has(error_of([] { StressCalibration::load("/nonexistent/cal.toml"); }),
                  "/nonexistent/cal.toml: cannot open the stress calibration file"));
}

// ---------------------------------------------------------------------------------------------------------------
// The file reader with the new columns

TEST(SensorFileInput, ReadsStressTemperatureAndAccelerationColumns) {
  const std::string p = write_temp("stress.csv",
                                   "time,sensor,angle_x_deg,angle_y_deg,angle_z_deg,acc_x,acc_y,acc_z,temperature_c,"
                                   "stress_x_kpa,stress_y_kpa,stress_z_kpa\n"
                                   "0,R1,0,0,0,0,0,9.81,160,10,20,30\n0.01,R1,1,0,0,0.1,0,9.8,161,11,21,x\n");
  const SensorFile f = read_sensor_file(p);
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_EQ(f.warnings[0], p + ":3: column 'stress_z_kpa': 'x' is not a number; kept as missing");
  EXPECT_FALSE(f.stress_from_voltage);
  const SensorSeries& s = f.sensors.at("R1");
  ASSERT_EQ(s.stress_kpa[0].size(), 2u);
  EXPECT_DOUBLE_EQ(s.stress_kpa[1][1], 21.0);
  EXPECT_TRUE(std::isnan(s.stress_kpa[2][1]));
  ASSERT_EQ(s.temperature_c.size(), 2u);
  EXPECT_DOUBLE_EQ(s.temperature_c[1], 161.0);
  EXPECT_DOUBLE_EQ(s.acc[2][0], 9.81);
  EXPECT_TRUE(s.omega[0].empty());
}

TEST(SensorFileInput, VoltagesBecomeStressesByEquation1) {
  const std::string cal_path = write_temp("cal_file.toml", kCal);
  const StressCalibration cal = StressCalibration::load(cal_path);
  const std::string p = write_temp("volts.csv",
                                   "time,sensor,angle_x_deg,angle_y_deg,angle_z_deg,u_x,u_y,u_z,temperature_c\n"
                                   "0,R1,0,0,0,2.5,2.3,2.38,25\n0,R2,0,0,0,2.32,1.7,2.04,165\n"
                                   "0,R7,0,0,0,2.32,1.7,2.04,165\n0.01,R7,0,0,0,2.32,1.7,2.04,165\n"
                                   "0.01,R1,0,0,0,2.5,2.3,2.38,-5\n");
  EXPECT_TRUE(has(error_of([&] { read_sensor_file(p); }), "no stress calibration"))
      << error_of([&] { read_sensor_file(p); });
  const SensorFile f = read_sensor_file(p, &cal);
  EXPECT_TRUE(f.stress_from_voltage);
  EXPECT_EQ(f.rows_used, 5u);
  EXPECT_NEAR(f.sensors.at("R1").stress_kpa[0][0], -133365.73076600206, 1e-6);
  EXPECT_NEAR(f.sensors.at("R2").stress_kpa[1][0], -51303.63381865534, 1e-6);
  EXPECT_TRUE(std::isnan(f.sensors.at("R1").stress_kpa[0][1]));  // -5 degC: no ln T
  EXPECT_TRUE(std::isnan(f.sensors.at("R7").stress_kpa[0][0]));
  ASSERT_EQ(f.warnings.size(), 2u);  // R7 noted once, not per row
  EXPECT_TRUE(has(f.warnings[0], p + ":4: sensor 'R7' is not in the stress calibration " + cal_path)) << f.warnings[0];
  EXPECT_TRUE(has(f.warnings[1], p + ":6: temperature -5 degC is not > 0")) << f.warnings[1];
  // Without a temperature column the calibration's default (25 degC here) is used.
  const std::string q = write_temp("volts_notemp.csv",
                                   "time,sensor,angle_x_deg,angle_y_deg,angle_z_deg,u_x,u_y,u_z\n"
                                   "0,R1,0,0,0,2.5,2.3,2.38\n");
  EXPECT_NEAR(read_sensor_file(q, &cal).sensors.at("R1").stress_kpa[0][0], -133365.73076600206, 1e-6);
}

// ---------------------------------------------------------------------------------------------------------------
// Butterworth low-pass

TEST(SignalButterworth, CoefficientsOfTheQuarterRateFilter) {
  // fc = fs / 4: K = tan(pi / 4) = 1, n = 1 / (2 + sqrt2): b0 = b2 = n, b1 = 2 n, a1 = 0, a2 = (2 - sqrt2) n.
  const Biquad q = butterworth_lowpass(25.0, 100.0);
  const double n = 1.0 / (2.0 + std::sqrt(2.0));
  EXPECT_NEAR(q.b0, n, 1e-15);
  EXPECT_NEAR(q.b1, 2.0 * n, 1e-15);
  EXPECT_NEAR(q.b2, n, 1e-15);
  EXPECT_NEAR(q.a1, 0.0, 1e-15);
  EXPECT_NEAR(q.a2, (2.0 - std::sqrt(2.0)) * n, 1e-15);
  EXPECT_THROW(butterworth_lowpass(50.0, 100.0), InputError);
  EXPECT_THROW(butterworth_lowpass(0.0, 100.0), InputError);
  EXPECT_THROW(butterworth_lowpass(1.0, -1.0), InputError);
}

TEST(SignalButterworth, CausalImpulseResponseIsTheBiquads) {
  const double fc = 5.0, fs = 100.0;
  const double K = std::tan(kPi * fc / fs), n = 1.0 / (1.0 + std::sqrt(2.0) * K + K * K);
  const double b0 = K * K * n, b1 = 2.0 * b0, b2 = b0, a1 = 2.0 * (K * K - 1.0) * n,
               a2 = (1.0 - std::sqrt(2.0) * K + K * K) * n;
  LowPass f(fc, fs);
  f.reset(0.0);
  std::vector<double> h;
  for (int k = 0; k < 200; ++k) h.push_back(f.step(k == 0 ? 1.0 : 0.0));
  // h[n] = sum b_k d[n-k] - a1 h[n-1] - a2 h[n-2].
  EXPECT_NEAR(h[0], b0, 1e-15);
  EXPECT_NEAR(h[1], b1 - a1 * b0, 1e-15);
  EXPECT_NEAR(h[2], b2 - a1 * h[1] - a2 * h[0], 1e-15);
  double sum = h[0] + h[1] + h[2];
  for (int k = 3; k < 200; ++k) {
    EXPECT_NEAR(h[k], -a1 * h[k - 1] - a2 * h[k - 2], 1e-15) << k;
    sum += h[k];
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);  // DC gain 1
  // Primed by its first sample: a constant comes through unchanged from the start.
  LowPass g(fc, fs);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(g.step(42.0), 42.0, 1e-12);
  EXPECT_TRUE(std::isnan(g.step(std::nan(""))));
  EXPECT_NEAR(g.step(42.0), 42.0, 1e-12);  // a NaN left the state alone
}

TEST(SignalButterworth, CausalGainAtTheCutoffIsMinus3dB) {
  const double fc = 4.0, fs = 100.0;
  EXPECT_NEAR(biquad_gain(butterworth_lowpass(fc, fs), fc, fs), 1.0 / std::sqrt(2.0), 1e-12);
  LowPass f(fc, fs);
  f.reset(0.0);
  std::vector<double> y;
  for (double v : sine(4000, fc, fs)) y.push_back(f.step(v));
  double amp = 0.0, phase = 0.0;
  sine_fit(y, fc, fs, amp, phase);
  EXPECT_NEAR(amp, 1.0 / std::sqrt(2.0), 0.01 / std::sqrt(2.0));
  EXPECT_NEAR(phase, -kPi / 2.0, 1e-2);  // a second-order Butterworth lags 90 degrees at its cut-off
}

TEST(SignalFiltfilt, GainOneAtDcAHalfAtTheCutoffAndSmallFarAbove) {
  const double fc = 5.0, fs = 100.0;
  const std::vector<double> dc(500, 3.25);
  for (double v : filtfilt(dc, fc, fs)) EXPECT_NEAR(v, 3.25, 1e-12);
  double amp = 0.0, phase = 0.0;
  // Forward-backward squares the magnitude: |H(fc)|^2 = 1/2 (within 1 %), zero phase.
  sine_fit(filtfilt(sine(4000, fc, fs), fc, fs), fc, fs, amp, phase);
  EXPECT_NEAR(amp, 0.5, 0.005);
  EXPECT_NEAR(phase, 0.0, 1e-3);
  // Five times the cut-off: the analogue |H|^2 = 1 / (1 + 5^4) = 1.6e-3; the bilinear transform gives less.
  sine_fit(filtfilt(sine(4000, 5.0 * fc, fs), fc, fs), 5.0 * fc, fs, amp, phase);
  EXPECT_LT(amp, 1.6e-3);
  const double g = biquad_gain(butterworth_lowpass(fc, fs), 5.0 * fc, fs);
  EXPECT_NEAR(amp, g * g, 1e-4);
}

TEST(SignalFiltfilt, NoPhaseLagBelowTheCutoffAndEdgesKept) {
  const double fc = 5.0, fs = 100.0, f = 0.5;  // a tenth of the cut-off: |H|^2 = 1 / (1 + 1e-4)
  const std::vector<double> x = sine(1000, f, fs);
  const std::vector<double> y = filtfilt(x, fc, fs);
  double amp = 0.0, phase = 0.0;
  sine_fit(y, f, fs, amp, phase);
  EXPECT_NEAR(phase, 0.0, 1e-4);
  EXPECT_NEAR(amp, 1.0, 1e-3);
  double worst = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) worst = std::max(worst, std::abs(y[k] - x[k]));
  EXPECT_LT(worst, 2e-3);  // the odd reflection keeps the ends too
  // A ramp (odd reflection continues it exactly) comes through unchanged.
  std::vector<double> ramp(300);
  for (std::size_t k = 0; k < ramp.size(); ++k) ramp[k] = 2.0 + 0.1 * static_cast<double>(k);
  const std::vector<double> r = filtfilt(ramp, fc, fs);
  for (std::size_t k = 0; k < ramp.size(); ++k) EXPECT_NEAR(r[k], ramp[k], 1e-6) << k;  // edge transients ~e^-13
  // Short inputs.
  EXPECT_TRUE(filtfilt({}, fc, fs).empty());
  EXPECT_EQ(filtfilt({7.0}, fc, fs), std::vector<double>{7.0});
  EXPECT_EQ(filtfilt({1.0, 3.0, 5.0}, fc, fs).size(), 3u);
  EXPECT_THROW(filtfilt({1.0, std::nan(""), 2.0}, fc, fs), std::invalid_argument);
}

TEST(SignalFiltfilt, LowpassSeriesFiltersEverySeriesAndKeepsMissingSamples) {
  SensorSeries s;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double fs = 100.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k / fs;
    s.t.push_back(t);
    for (int a = 0; a < 3; ++a) {
      s.angle[a].push_back(10.0 * std::sin(2.0 * kPi * 0.5 * t) + noise(rng));
      s.omega[a].push_back(noise(rng));
      s.stress_kpa[a].push_back(100.0 + noise(rng));
    }
  }
  s.omega[1][500] = std::nan("");
  lowpass_series(s, 2.0);
  EXPECT_TRUE(s.acc[0].empty());
  EXPECT_TRUE(std::isnan(s.omega[1][500]));
  EXPECT_TRUE(std::isfinite(s.omega[1][499]) && std::isfinite(s.omega[1][501]));
  auto rms = [](const std::vector<double>& v, double mean) {
    double q = 0.0;
    for (double x : v) q += (x - mean) * (x - mean);
    return std::sqrt(q / static_cast<double>(v.size()));
  };
  // White noise of unit variance through |H|^2 at fc/fs = 0.02 keeps roughly 1.5 fc / (fs/2) of its variance.
  EXPECT_LT(rms(s.omega[0], 0.0), 0.3);
  EXPECT_LT(rms(s.stress_kpa[2], 100.0), 0.3);
  double err = 0.0;
  for (int k = 0; k < 2000; ++k) err += std::pow(s.angle[0][k] - 10.0 * std::sin(2.0 * kPi * 0.5 * k / fs), 2) / 2000.0;
  EXPECT_LT(std::sqrt(err), 0.3);                     // the sine kept, the noise (rms 1) mostly gone
  EXPECT_THROW(lowpass_series(s, 60.0), InputError);  // above the Nyquist frequency of 50 Hz
}

// ---------------------------------------------------------------------------------------------------------------
// Measurement noise for the Kalman R

TEST(SignalNoise, EstimateGivesTheKnownVarianceOfGaussianNoise) {
  std::mt19937_64 rng(20240601);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double fs = 100.0, sa = 0.3, so = 2.0, rho = 0.4;  // angle noise 0.3 deg, omega 2 deg/s, correlation 0.4
  SensorSeries s;
  for (int k = 0; k < 6000; ++k) {
    const double t = k / fs;
    s.t.push_back(t);
    const double e1 = unit(rng), e2 = unit(rng);
    const std::array<double, 3> amp{5.0, 8.0, 12.0};
    for (int a = 0; a < 3; ++a) {
      const double w = 2.0 * kPi * 0.5;  // a gyration at 30 rpm
      const double na = sa * (a == 0 ? e1 : unit(rng));
      const double no = so * (a == 0 ? rho * e1 + std::sqrt(1.0 - rho * rho) * e2 : unit(rng));
      s.angle[a].push_back(amp[a] * std::sin(w * t + a) + na);
      s.omega[a].push_back(amp[a] * w * std::cos(w * t + a) + no);
    }
  }
  const NoiseEstimate e = estimate_noise(s, 5.0);
  EXPECT_FALSE(e.omega_from_angle);
  EXPECT_EQ(e.samples, 6000u);
  EXPECT_NEAR(e.fs, fs, 1e-9);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(e.var_angle[a], sa * sa, 0.1 * sa * sa) << a;
    EXPECT_NEAR(e.var_omega[a], so * so, 0.1 * so * so) << a;
  }
  EXPECT_NEAR(e.cov[0], rho * sa * so, 0.1 * rho * sa * so);
  EXPECT_NEAR(e.cov[1], 0.0, 0.05 * sa * so);
  // Without omega columns, omega from central differences: white angle noise gives var_angle / (2 dt^2).
  SensorSeries d = s;
  for (auto& v : d.omega) v.clear();
  const NoiseEstimate ed = estimate_noise(d, 5.0);
  EXPECT_TRUE(ed.omega_from_angle);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(ed.var_angle[a], sa * sa, 0.1 * sa * sa) << a;
    const double expect = sa * sa * fs * fs / 2.0;
    EXPECT_NEAR(ed.var_omega[a], expect, 0.1 * expect) << a;
    EXPECT_NEAR(ed.cov[a], 0.0, 0.05 * std::sqrt(sa * sa * expect)) << a;
  }
  EXPECT_THROW(estimate_noise(s, 60.0), InputError);
  SensorSeries tiny;
  tiny.t = {0.0, 0.01};
  for (auto& v : tiny.angle) v = {0.0, 1.0};
  EXPECT_TRUE(std::isnan(estimate_noise(tiny, 5.0).var_angle[0]));
}
