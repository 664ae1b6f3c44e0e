#include "convert.hpp"

#include <usbl/io/fixes_file.hpp>
#include <usbl/io/navigation_file.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

namespace usbl::python {

using namespace pybind11::literals;

namespace {

YAML::Node node_from_python(const py::handle& value) {
  if (value.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::dict>(value)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [key, item] : py::reinterpret_borrow<py::dict>(value)) {
      map[py::str(key).cast<std::string>()] = node_from_python(item);
    }
    return map;
  }
  if (py::isinstance<py::str>(value)) return YAML::Node(value.cast<std::string>());
  // numpy arrays and scalars: their Python equivalents (nested lists, float, int, bool).
  if (py::hasattr(value, "tolist") && !py::isinstance<py::list>(value)) return node_from_python(value.attr("tolist")());
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    YAML::Node sequence(YAML::NodeType::Sequence);
    for (const auto& item : value) sequence.push_back(node_from_python(item));
    return sequence;
  }
  if (py::isinstance<py::bool_>(value)) return YAML::Node(value.cast<bool>());
  if (py::isinstance<py::int_>(value)) return YAML::Node(value.cast<long long>());
  if (py::isinstance<py::float_>(value)) {
    // 17 significant digits: the parser reads back the same double.
    std::ostringstream text;
    text.precision(std::numeric_limits<double>::max_digits10);
    text << value.cast<double>();
    return YAML::Node(text.str());
  }
  if (is_path_like(value)) return YAML::Node(to_path(value).string());
  throw py::type_error("cannot express a " + py::str(py::type::of(value).attr("__name__")).cast<std::string>() +
                       " in a configuration; use dict, list, str, bool, int, float or None");
}

std::vector<double> column(const py::dict& table, const char* name, std::size_t& rows) {
  if (!table.contains(name)) throw std::invalid_argument(std::string("missing column ") + name);
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(table[name]);
  if (!values || values.ndim() != 1)
    throw std::invalid_argument(std::string("column ") + name + " must be a 1-D array");
  const auto n = static_cast<std::size_t>(values.shape(0));
  if (rows != std::numeric_limits<std::size_t>::max() && n != rows) {
    throw std::invalid_argument(std::string("column ") + name + " has " + std::to_string(n) + " rows, expected " +
                                std::to_string(rows));
  }
  rows = n;
  return {values.data(), values.data() + n};
}

std::vector<std::string> text_column(const py::dict& table, const char* name, std::size_t rows) {
  std::vector<std::string> texts;
  if (!table.contains(name)) {
    texts.assign(rows, "");
    return texts;
  }
  for (const auto& item : table[name]) texts.push_back(py::str(item).cast<std::string>());
  if (texts.size() != rows) {
    throw std::invalid_argument(std::string("column ") + name + " has " + std::to_string(texts.size()) +
                                " rows, expected " + std::to_string(rows));
  }
  return texts;
}

std::optional<double> present(double v) {
  return std::isnan(v) ? std::nullopt : std::optional<double>(v);
}

}  // namespace

bool is_path_like(const py::handle& value) {
  return py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__");
}

std::filesystem::path to_path(const py::handle& value) {
  return std::filesystem::path(py::module_::import("os").attr("fspath")(value).cast<std::string>());
}

std::string yaml_from_python(const py::handle& value) {
  YAML::Emitter out;
  out << node_from_python(value);
  return std::string(out.c_str()) + "\n";
}

io::SystemConfig to_config(const py::handle& value) {
  if (py::isinstance<io::SystemConfig>(value)) return value.cast<io::SystemConfig>();
  if (py::isinstance<py::dict>(value)) return io::parse_system_config(yaml_from_python(value), "<dict>", ".");
  if (is_path_like(value)) {
    const auto path = to_path(value);
    return read_file(path, [&] { return io::load_system_config(path); });
  }
  throw py::type_error("config must be a usbl.Config, a dict or a path");
}

positioning::Navigation to_navigation(const py::handle& value) {
  if (is_path_like(value)) {
    const auto path = to_path(value);
    return read_file(path, [&] { return io::read_navigation_csv(path); });
  }
  if (!py::isinstance<py::dict>(value)) throw py::type_error("navigation must be a dict of arrays or a path");
  const auto table = py::reinterpret_borrow<py::dict>(value);
  std::size_t rows = std::numeric_limits<std::size_t>::max();
  const auto t = column(table, "time_s", rows), e = column(table, "east_m", rows), n = column(table, "north_m", rows),
             u = column(table, "up_m", rows), h = column(table, "heading_deg", rows),
             p = column(table, "pitch_deg", rows), r = column(table, "roll_deg", rows);
  std::vector<positioning::NavRecord> records(rows);
  for (std::size_t k = 0; k < rows; ++k) {
    records[k].time_s = t[k];
    records[k].origin_local_m = Eigen::Vector3d(e[k], n[k], u[k]);
    records[k].heading_deg = h[k];
    records[k].pitch_deg = p[k];
    records[k].roll_deg = r[k];
  }
  return positioning::Navigation(std::move(records));
}

py::dict navigation_dict(const std::vector<positioning::NavRecord>& records) {
  std::vector<double> t, e, n, u, h, p, r;
  for (const auto& rec : records) {
    t.push_back(rec.time_s);
    e.push_back(rec.origin_local_m.x());
    n.push_back(rec.origin_local_m.y());
    u.push_back(rec.origin_local_m.z());
    h.push_back(rec.heading_deg);
    p.push_back(rec.pitch_deg);
    r.push_back(rec.roll_deg);
  }
  py::dict d;
  d["time_s"] = to_array(t);
  d["east_m"] = to_array(e);
  d["north_m"] = to_array(n);
  d["up_m"] = to_array(u);
  d["heading_deg"] = to_array(h);
  d["pitch_deg"] = to_array(p);
  d["roll_deg"] = to_array(r);
  return d;
}

// The tracker's extension columns after `flags` (formats.md), in the file's order.
constexpr const char* kFilteredColumns[] = {"filt_x_m",       "filt_y_m",       "filt_z_m",
                                            "filt_sigma_x_m", "filt_sigma_y_m", "filt_sigma_z_m"};

py::dict fixes_dict(const std::vector<positioning::Fix>& fixes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto& columns = io::fixes_csv_columns();
  std::vector<std::vector<double>> numbers(columns.size());
  std::vector<std::string> transponders, statuses, flags;
  std::vector<long long> pings, tracked;
  std::vector<std::vector<double>> filtered(6);
  for (const auto& f : fixes) {
    pings.push_back(f.ping);
    tracked.push_back(f.tracked ? 1 : 0);
    for (int k = 0; k < 3; ++k) {
      filtered[static_cast<std::size_t>(k)].push_back(f.filtered_m ? (*f.filtered_m)(k) : nan);
      filtered[static_cast<std::size_t>(k) + 3].push_back(f.filtered_sigma_m ? (*f.filtered_sigma_m)(k) : nan);
    }
    transponders.push_back(f.transponder);
    statuses.emplace_back(positioning::to_string(f.status));
    flags.push_back(f.flags);
    const std::optional<double> values[] = {f.t_tx_s,
                                            f.t_rx_s,
                                            f.snr_db,
                                            f.slant_range_m,
                                            f.tdoa_13_s,
                                            f.tdoa_24_s,
                                            f.phase_13_rad,
                                            f.phase_24_rad,
                                            f.cos_x,
                                            f.cos_y,
                                            f.p_array_m ? std::optional<double>((*f.p_array_m)(0)) : std::nullopt,
                                            f.p_array_m ? std::optional<double>((*f.p_array_m)(1)) : std::nullopt,
                                            f.p_array_m ? std::optional<double>((*f.p_array_m)(2)) : std::nullopt,
                                            f.p_local_m ? std::optional<double>((*f.p_local_m)(0)) : std::nullopt,
                                            f.p_local_m ? std::optional<double>((*f.p_local_m)(1)) : std::nullopt,
                                            f.p_local_m ? std::optional<double>((*f.p_local_m)(2)) : std::nullopt};
    for (std::size_t k = 0; k < std::size(values); ++k) numbers[k + 3].push_back(values[k].value_or(nan));
  }
  py::dict d;
  d["ping"] = py::array_t<long long>(static_cast<py::ssize_t>(pings.size()), pings.data());
  d["transponder"] = to_str_array(transponders);
  d["status"] = to_str_array(statuses);
  for (std::size_t k = 3; k < columns.size(); ++k) d[py::str(columns[k])] = to_array(numbers[k]);
  d["flags"] = to_str_array(flags);
  d["tracked"] = py::array_t<long long>(static_cast<py::ssize_t>(tracked.size()), tracked.data());
  for (std::size_t k = 0; k < 6; ++k) d[py::str(kFilteredColumns[k])] = to_array(filtered[k]);
  return d;
}

std::vector<positioning::Fix> to_fixes(const py::handle& value) {
  if (is_path_like(value)) {
    const auto path = to_path(value);
    return read_file(path, [&] { return io::read_fixes_csv(path); });
  }
  if (!py::isinstance<py::dict>(value)) throw py::type_error("fixes must be a dict of arrays or a path");
  const auto table = py::reinterpret_borrow<py::dict>(value);
  std::size_t rows = std::numeric_limits<std::size_t>::max();
  const auto& columns = io::fixes_csv_columns();
  const auto ping = column(table, "ping", rows);
  const auto transponder = text_column(table, "transponder", rows);
  const auto status = text_column(table, "status", rows);
  const auto flags = text_column(table, "flags", rows);
  std::vector<std::vector<double>> numbers;
  for (std::size_t k = 3; k < columns.size(); ++k) numbers.push_back(column(table, columns[k].c_str(), rows));
  // The tracker's columns are optional (dicts made before them still convert).
  std::vector<double> tracked;
  if (table.contains("tracked")) tracked = column(table, "tracked", rows);
  std::vector<std::vector<double>> filtered;
  if (std::all_of(std::begin(kFilteredColumns), std::end(kFilteredColumns),
                  [&](const char* name) { return table.contains(name); })) {
    for (const char* name : kFilteredColumns) filtered.push_back(column(table, name, rows));
  }
  std::vector<positioning::Fix> fixes(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    auto& f = fixes[i];
    f.ping = static_cast<int>(ping[i]);
    f.transponder = transponder[i];
    const auto parsed = positioning::fix_status_from_string(status[i]);
    if (!parsed) throw std::invalid_argument("fixes row " + std::to_string(i) + ": unknown status '" + status[i] + "'");
    f.status = *parsed;
    f.t_tx_s = numbers[0][i];
    std::optional<double>* targets[] = {&f.t_rx_s,       &f.snr_db,       &f.slant_range_m, &f.tdoa_13_s, &f.tdoa_24_s,
                                        &f.phase_13_rad, &f.phase_24_rad, &f.cos_x,         &f.cos_y};
    for (std::size_t k = 0; k < std::size(targets); ++k) *targets[k] = present(numbers[k + 1][i]);
    if (const auto x = present(numbers[10][i]), y = present(numbers[11][i]), z = present(numbers[12][i]); x && y && z) {
      f.p_array_m = Eigen::Vector3d(*x, *y, *z);
    }
    if (const auto e = present(numbers[13][i]), n = present(numbers[14][i]), u = present(numbers[15][i]); e && n && u) {
      f.p_local_m = Eigen::Vector3d(*e, *n, *u);
    }
    f.flags = flags[i];
    if (!tracked.empty()) f.tracked = tracked[i] != 0.0;
    if (filtered.size() == 6) {
      Eigen::Vector3d p, sigma;
      bool all = true;
      for (int k = 0; k < 3; ++k) {
        const auto v = present(filtered[static_cast<std::size_t>(k)][i]);
        const auto sv = present(filtered[static_cast<std::size_t>(k) + 3][i]);
        all = all && v && sv;
        p(k) = v.value_or(0.0);
        sigma(k) = sv.value_or(0.0);
      }
      if (all) {
        f.filtered_m = p;
        f.filtered_sigma_m = sigma;
      }
    }
  }
  return fixes;
}

py::array_t<double> to_array(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

py::array to_str_array(const std::vector<std::string>& texts) {
  py::list items;
  for (const auto& t : texts) items.append(py::str(t));
  return py::module_::import("numpy").attr("array")(items, "dtype"_a = "str");
}

}  // namespace usbl::python
