#include "dymslam/core/ply_io.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "dymslam/core/atomic_file.h"

namespace dymslam {
namespace {

std::string header(std::size_t n) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment DymSLAM dense map\nelement vertex " << n
    << "\nproperty float x\nproperty float y\nproperty float z\n"
       "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  return h.str();
}

constexpr std::size_t kRecord = 3 * sizeof(float) + 3;

}  // namespace

void ColoredCloud::append(const ColoredCloud& other, const SE3& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  xyz.reserve(xyz.size() + other.size());
  for (const Eigen::Vector3f& p : other.xyz) xyz.push_back(R * p + t);
  rgb.insert(rgb.end(), other.rgb.begin(), other.rgb.end());
}

std::size_t plyBytes(std::size_t n) { return header(n).size() + n * kRecord; }

Status writePly(const std::string& path, const ColoredCloud& cloud) {
  if (cloud.rgb.size() != cloud.xyz.size())
    return Error{"PLY " + path + ": " + std::to_string(cloud.xyz.size()) + " points but " +
                 std::to_string(cloud.rgb.size()) + " colours"};
  std::string out = header(cloud.size());
  const std::size_t off = out.size();
  out.resize(off + cloud.size() * kRecord);
  char* p = &out[off];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float v[3] = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z()};
    std::memcpy(p, v, sizeof(v));  // the host is little-endian (x86-64, ARM64)
    std::memcpy(p + sizeof(v), cloud.rgb[i].data(), 3);
    p += kRecord;
  }
  Status s = writeFileAtomic(path, out);
  if (!s.ok()) return Error{"PLY " + path + ": " + s.message()};
  return Status::Ok();
}

Result<ColoredCloud> readPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"PLY " + path + ": cannot open"};
  std::string line;
  std::size_t n = 0;
  bool binary = false, have_vertex = false;
  std::vector<std::string> props;
  if (!std::getline(in, line) || line != "ply") return Error{"PLY " + path + ": not a PLY file"};
  while (std::getline(in, line)) {
    if (line == "end_header") break;
    std::istringstream ss(line);
    std::string w;
    ss >> w;
    if (w == "format") {
      std::string f;
      ss >> f;
      binary = f == "binary_little_endian";
    } else if (w == "element") {
      std::string e, count;
      ss >> e >> count;
      have_vertex = e == "vertex";
      // the count as written: digits only (a negative one must not wrap to a huge size_t)
      if (count.empty() || count.size() > 18 || count.find_first_not_of("0123456789") != std::string::npos)
        return Error{"PLY " + path + ": bad element count '" + count + "'"};
      n = static_cast<std::size_t>(std::stoll(count));
    } else if (w == "property") {
      std::string type, name;
      ss >> type >> name;
      props.push_back(type + " " + name);
    }
  }
  const std::vector<std::string> want = {"float x", "float y", "float z", "uchar red", "uchar green", "uchar blue"};
  if (!binary || !have_vertex || props != want)
    return Error{"PLY " + path + ": expected binary_little_endian vertices with x y z float, red green blue uchar"};
  // no allocation beyond what the file holds (the header's count is not trusted)
  const std::streampos here = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff left = in.tellg() - here;
  in.seekg(here);
  if (here < 0 || left < 0 || n > static_cast<std::size_t>(left) / kRecord)
    return Error{"PLY " + path + ": truncated (" + std::to_string(n) + " vertices announced, " +
                 std::to_string(left < 0 ? 0 : left / static_cast<std::streamoff>(kRecord)) + " in the file)"};
  std::string data(n * kRecord, '\0');
  if (n && !in.read(&data[0], static_cast<std::streamsize>(data.size())))
    return Error{"PLY " + path + ": truncated (" + std::to_string(n) + " vertices announced)"};
  ColoredCloud c;
  c.xyz.resize(n);
  c.rgb.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    float v[3];
    std::memcpy(v, &data[i * kRecord], sizeof(v));
    c.xyz[i] = Eigen::Vector3f(v[0], v[1], v[2]);
    std::memcpy(c.rgb[i].data(), &data[i * kRecord + sizeof(v)], 3);
  }
  return c;
}

}  // namespace dymslam
