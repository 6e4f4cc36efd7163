// Reading sensor records: a lab SmartRock/SmartKli CSV file or pavedem's own sensors.csv (docs/analysis.md lists
// the columns). Bad rows never stop the analysis: each is reported with its row and column and skipped, and what is
// usable is analysed; only a file with nothing usable (or without the required columns) is an input error.
// One row parser (SensorRowParser) serves the file reader and live streams alike; raw SmartRock voltages become
// stresses by eq. 1 of the SmartRock study 2021 with a calibration file (StressCalibration).
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pavedem::analysis {

/// One sensor's record, in time order.
struct SensorSeries {
  std::vector<double> t;                          ///< s (lab time)
  std::array<std::vector<double>, 3> angle;       ///< degrees, x roll, y pitch, z yaw (ZYX Tait-Bryan), unwrapped
  std::array<std::vector<double>, 3> omega;       ///< deg/s, empty when the file has none
  std::array<std::vector<double>, 3> acc;         ///< m/s^2, empty when the file has none
  std::array<std::vector<double>, 3> stress_kpa;  ///< kPa per sensor axis, empty when the file has none
  std::vector<double> temperature_c;              ///< degrees Celsius, empty when the file has none
};

struct SensorFile {
  std::map<std::string, SensorSeries> sensors;  ///< by the `sensor` column, or "1" when the file has none
  std::vector<std::string> warnings;            ///< "FILE:ROW: column 'c': reason; row skipped", gaps, ...
  std::size_t rows_read = 0, rows_used = 0;
  bool from_quaternion = false;      ///< angles were computed from qw, qx, qy, qz columns
  bool stress_from_voltage = false;  ///< stresses from u_x, u_y, u_z (the SmartRock study 2021, eq. 1)
};

/// Coefficients of one strain-gauge axis in eq. 1 of the SmartRock study 2021: f = (U - U0 - b ln T - c) / (a A).
struct GaugeAxis {
  double a = 0.0;   ///< V / (kPa m^2) as eq. 1 implies (the SmartRock study 2021's Table 1 prints no units)
  double b = 0.0;   ///< V (per unit of ln T, T in degrees Celsius)
  double c = 0.0;   ///< V
  double u0 = 0.0;  ///< V, the base voltage before compaction
};

/// One sensor's calibration: axes x, y, z and the strain-gauge area A (not in the SmartRock study 2021:
/// a calibration key).
struct SensorGauge {
  std::array<GaugeAxis, 3> axis;
  double area_m2 = 0.0;  ///< m^2
};

/// Voltage-to-stress calibration of SmartRock sensors (the SmartRock study 2021, eq. 1), by sensor name. Loaded
/// from a TOML file (docs/analysis.md; examples/sensors/smartrock2021_table1.toml holds that study's Table 1).
struct StressCalibration {
  std::map<std::string, SensorGauge> sensors;
  std::optional<double> default_temperature_c;  ///< used when a record has no temperature_c column
  std::string source;                           ///< the file it was read from (for messages)

  /// Reads a calibration file. Throws InputError "FILE:LINE: key 'K': problem" (all problems at once) for a
  /// file that cannot be read or parsed, a missing or non-numeric coefficient, a = 0, A <= 0, T <= 0 or an
  /// unknown key.
  static StressCalibration load(const std::string& path);

  bool has(const std::string& sensor) const { return sensors.count(sensor) > 0; }

  /// Eq. 1 of the SmartRock study 2021, per axis: f = (U - U0 - b ln T - c) / (a A), f in kPa, U in V, T in degrees
  /// Celsius.
  /// NaN for an axis whose voltage is NaN, and for all axes when T is not > 0 (ln T undefined) or NaN.
  /// Throws InputError when `sensor` is not in the calibration.
  std::array<double, 3> stress_kpa(const std::string& sensor, const std::array<double, 3>& volts,
                                   double temperature_c) const;
};

/// One row of a sensor record, in lab units.
struct SensorRow {
  double time = 0.0;              ///< s
  std::string sensor;             ///< the `sensor` column, or "1" when there is none
  std::array<double, 3> angle{};  ///< deg, accumulated (unwrapped per sensor), x roll, y pitch, z yaw (ZYX)
  bool has_omega = false;
  std::array<double, 3> omega{};  ///< deg/s (NaN where a cell is not a number)
  bool has_acc = false;
  std::array<double, 3> acc{};  ///< m/s^2 (NaN where a cell is not a number)
  bool has_stress = false;
  std::array<double, 3> stress_kpa{};  ///< kPa, from stress_x_kpa.. columns or from u_x.. voltages (eq. 1)
  bool has_temperature = false;
  double temperature_c = 0.0;  ///< degrees Celsius (NaN when the cell is not a number)
};

/// Parses the rows of one sensor record (a file or a live stream) against its header.
class SensorRowParser {
 public:
  /// `header` is the header line; `source` names the file or stream in messages; `cal` optional voltage->stress
  /// calibration (kept by pointer: it must outlive the parser). Throws InputError("SOURCE:...") when required
  /// columns are missing (the message names them), or when the header has voltage columns u_x, u_y, u_z (and no
  /// stress_x_kpa.. columns) but no calibration is given, or the calibration has no default temperature and the
  /// header no temperature_c column.
  SensorRowParser(const std::string& header, std::string source, const StressCalibration* cal = nullptr);

  /// Parses one data line (not a comment or blank line; callers skip those). On success fills `row` and returns
  /// ""; otherwise returns the reason, e.g. "column 'angle_x_deg': 'abc' is not a number" (the caller adds
  /// file:row). Stateful: angles are unwrapped against the same sensor's previous accepted row (a step of more
  /// than 180 degrees is a wrap of 360); a row whose time is not after that sensor's previous accepted time is
  /// rejected ("column 'time': 0.01 is before the previous time 0.02 of sensor 1 (row 5); out of order").
  /// `line_no`, when not 0, is this line's number in the source, used to name the previous row in such messages.
  std::string parse(const std::string& line, SensorRow& row, std::size_t line_no = 0);

  /// Remarks on the last accepted row that did not reject it, e.g. "column 'omega_x': 'x' is not a number; kept
  /// as missing" (the caller adds file:row).
  const std::vector<std::string>& notes() const { return notes_; }

  const std::vector<std::string>& columns() const { return header_; }
  const std::string& source() const { return source_; }
  bool from_quaternion() const { return !have_angles_; }
  bool has_omega() const { return c_omega_[0] >= 0; }
  bool has_acc() const { return c_acc_[0] >= 0; }
  bool has_stress() const { return c_stress_[0] >= 0 || c_volt_[0] >= 0; }
  bool stress_from_voltage() const { return c_stress_[0] < 0 && c_volt_[0] >= 0; }
  bool has_temperature() const { return c_temp_ >= 0; }
  /// Forgets the per-sensor history (previous time and angle).
  void reset() { prev_.clear(); }

 private:
  struct Previous {
    double time = 0.0;
    std::array<double, 3> angle{};
    std::size_t line_no = 0;
  };
  std::vector<std::string> header_;
  std::string source_;
  const StressCalibration* cal_ = nullptr;
  int c_time_ = -1, c_sensor_ = -1, c_temp_ = -1;
  std::array<int, 3> c_angle_{-1, -1, -1}, c_omega_{-1, -1, -1}, c_acc_{-1, -1, -1}, c_stress_{-1, -1, -1},
      c_volt_{-1, -1, -1};
  std::array<int, 4> c_quat_{-1, -1, -1, -1};
  bool have_angles_ = false;
  std::map<std::string, Previous> prev_;
  std::set<std::string> uncalibrated_noted_;
  std::vector<std::string> notes_;
};

/// Reads `path`. Required: a header row with `time` and either `angle_x_deg, angle_y_deg, angle_z_deg` or
/// `qw, qx, qy, qz` (sensor to world); optional `sensor`, `omega_x..z` (deg/s), `acc_x..z`, `temperature_c`,
/// `stress_x_kpa..z`, or voltages `u_x..z` (V, with `cal`); other columns are ignored. Lines starting with '#' are
/// comments. Throws InputError naming the file (and the column) when a required column is missing, the file cannot
/// be read, or no row is usable.
SensorFile read_sensor_file(const std::string& path, const StressCalibration* cal = nullptr);

/// ZYX Tait-Bryan angles (roll about x, pitch about y, yaw about z; R = Rz(yaw) Ry(pitch) Rx(roll)) of the unit
/// quaternion (w, x, y, z), in degrees; the convention of pavedem's sensors.csv.
std::array<double, 3> quaternion_to_angles_deg(double w, double x, double y, double z);

}  // namespace pavedem::analysis
