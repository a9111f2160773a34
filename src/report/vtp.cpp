// SPDX-License-Identifier: Apache-2.0
#include "report/vtp.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "report/html.hpp"

namespace pdem::report {

namespace {

// The value of attribute `name` in the tag text `tag` ("" when absent).
std::string attribute(std::string_view tag, std::string_view name) {
  for (std::size_t p = tag.find(name); p != std::string_view::npos; p = tag.find(name, p + 1)) {
    const bool starts = p > 0 && (tag[p - 1] == ' ' || tag[p - 1] == '\n' || tag[p - 1] == '\t');
    const std::size_t q = p + name.size();
    if (!starts || q + 1 >= tag.size() || tag[q] != '=' || tag[q + 1] != '"') continue;
    const std::size_t e = tag.find('"', q + 2);
    if (e == std::string_view::npos) return "";
    return std::string(tag.substr(q + 2, e - q - 2));
  }
  return "";
}

template <class T>
T load(const char* p) {
  T v;
  char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// Appends n values of VTK type `type` read from p as doubles; false for an unknown type.
bool widen(const std::string& type, const char* p, std::size_t bytes, std::vector<double>& out) {
  auto all = [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t k = 0; k + sizeof(T) <= bytes; k += sizeof(T))
      out.push_back(static_cast<double>(load<T>(p + k)));
    return true;
  };
  if (type == "Float64") return all(double{});
  if (type == "Float32") return all(float{});
  if (type == "Int64") return all(std::int64_t{});
  if (type == "UInt64") return all(std::uint64_t{});
  if (type == "Int32") return all(std::int32_t{});
  if (type == "UInt32") return all(std::uint32_t{});
  if (type == "Int16") return all(std::int16_t{});
  if (type == "UInt16") return all(std::uint16_t{});
  if (type == "Int8") return all(std::int8_t{});
  if (type == "UInt8") return all(std::uint8_t{});
  return false;
}

}  // namespace

const VtpArray* VtpFile::find(const std::string& key) const {
  const auto it = arrays.find(key);
  return it == arrays.end() ? nullptr : &it->second;
}

VtpFile read_vtp(const std::filesystem::path& file) {
  const auto text = read_text(file);
  auto fail = [&](const std::string& why) {
    return std::runtime_error(fmt::format("{}: {}", file.string(), why));
  };
  if (!text) throw fail("cannot read");
  const std::string& s = *text;
  const std::size_t app = s.find("<AppendedData");
  if (app == std::string::npos) throw fail("no <AppendedData> (not a raw appended VTK file)");
  const std::size_t head_end = s.find('>', app);
  const std::size_t underscore = s.find('_', head_end);
  if (head_end == std::string::npos || underscore == std::string::npos)
    throw fail("malformed <AppendedData>");
  const std::string_view xml(s.data(), app);
  const std::size_t vtkfile = xml.find("<VTKFile");
  if (vtkfile == std::string_view::npos) throw fail("no <VTKFile> element");
  const std::string_view root = xml.substr(vtkfile, xml.find('>', vtkfile) - vtkfile);
  if (attribute(root, "header_type") != "UInt64") throw fail("only header_type=\"UInt64\" is read");
  if (attribute(root, "byte_order") != "LittleEndian")
    throw fail("only byte_order=\"LittleEndian\" is read");
  if (attribute(std::string_view(s).substr(app, head_end - app), "encoding") != "raw")
    throw fail("only raw appended data is read");
  const char* data = s.data() + underscore + 1;
  const std::size_t data_size = s.size() - underscore - 1;

  VtpFile out;
  std::string element;
  for (std::size_t p = xml.find('<'); p != std::string_view::npos; p = xml.find('<', p + 1)) {
    const std::size_t e = xml.find('>', p);
    if (e == std::string_view::npos) break;
    const std::string_view tag = xml.substr(p + 1, e - p - 1);
    const std::string_view name = tag.substr(0, tag.find_first_of(" \n\t/"));
    if (name != "DataArray") {
      for (const char* sec :
           {"PointData", "CellData", "FieldData", "Points", "Verts", "Lines", "Strips", "Polys"})
        if (name == sec) element = sec;
      continue;
    }
    const std::string key = element + "/" + attribute(tag, "Name");
    if (attribute(tag, "format") != "appended")
      throw fail(fmt::format("array {}: only appended arrays are read", key));
    const std::string comps = attribute(tag, "NumberOfComponents");
    std::uint64_t offset = 0;
    try {
      offset = std::stoull(attribute(tag, "offset"));
    } catch (const std::exception&) {
      throw fail(fmt::format("array {}: no offset", key));
    }
    if (offset + 8 > data_size) throw fail(fmt::format("array {}: offset past the end", key));
    const std::uint64_t bytes = load<std::uint64_t>(data + offset);
    if (bytes > data_size - offset - 8)
      throw fail(fmt::format("array {}: {} bytes past the end of the file", key, bytes));
    VtpArray a;
    a.components = comps.empty() ? 1 : std::max(1, std::stoi(comps));
    if (!widen(attribute(tag, "type"), data + offset + 8, bytes, a.values))
      throw fail(fmt::format("array {}: unknown type '{}'", key, attribute(tag, "type")));
    out.arrays[key] = std::move(a);
  }
  return out;
}

std::vector<std::pair<double, std::filesystem::path>> read_pvd(const std::filesystem::path& pvd) {
  std::vector<std::pair<double, std::filesystem::path>> frames;
  const auto text = read_text(pvd);
  if (!text) return frames;
  const std::string& s = *text;
  for (std::size_t p = s.find("<DataSet"); p != std::string::npos; p = s.find("<DataSet", p + 1)) {
    const std::size_t e = s.find('>', p);
    if (e == std::string::npos) break;
    const std::string_view tag(s.data() + p, e - p);
    const std::string file = attribute(tag, "file"), step = attribute(tag, "timestep");
    if (file.empty()) continue;
    double t = 0.0;
    try {
      t = step.empty() ? 0.0 : std::stod(step);
    } catch (const std::exception&) {
    }
    // Attribute values are XML-escaped by the writer; undo the escapes it makes.
    std::string f = file;
    for (const auto& [from, to] : {std::pair{"&quot;", "\""}, std::pair{"&lt;", "<"},
                                   std::pair{"&gt;", ">"}, std::pair{"&amp;", "&"}})
      for (std::size_t q = f.find(from); q != std::string::npos; q = f.find(from, q + 1))
        f.replace(q, std::strlen(from), to);
    frames.emplace_back(t, pvd.parent_path() / f);
  }
  return frames;
}

}  // namespace pdem::report
