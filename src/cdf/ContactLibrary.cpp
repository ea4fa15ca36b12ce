#include "cdf_mppi/cdf/ContactLibrary.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <random>
#include <thread>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/robot/MeshLoader.h"

namespace cdf_mppi {

namespace {

constexpr char kMagic[8] = {'C', 'D', 'F', 'L', 'I', 'B', '\0', '\1'};

std::uint64_t fnv1a(const char* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i)
    h = (h ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  return h;
}

/// Greedy farthest-point selection of up to `keep` rows of `points`.
std::vector<int> farthestPoints(const std::vector<ContactSet::Vector>& points, int keep) {
  std::vector<int> chosen;
  if (points.empty()) return chosen;
  std::vector<double> nearest(points.size(), std::numeric_limits<double>::infinity());
  int next = 0;
  while (static_cast<int>(chosen.size()) < keep) {
    const int added = next;
    chosen.push_back(added);
    double farthest = -1.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      nearest[i] = std::min(nearest[i], (points[i] - points[added]).squaredNorm());
      if (nearest[i] > farthest) farthest = nearest[i], next = static_cast<int>(i);
    }
    if (farthest <= 1e-12) break;  // everything left duplicates a chosen one
  }
  return chosen;
}

/// Largest distance from frame 0's origin that any point of body b reaches.
double bodyReach(const ContactSet& contacts, int b) {
  const CapsuleBody& body = contacts.body(b);
  double reach = 0.0;
  for (const Capsule& c : body.capsules)
    reach = std::max(reach, c.farthestFrom(Eigen::Vector3d::Zero()));
  for (int i = 1; i <= body.joint; ++i)
    reach += contacts.chain().linkLength(i);
  return reach;
}

}  // namespace

ContactLibrary::Options ContactLibrary::Options::small() {
  Options o;
  o.cellSize = 0.08;
  o.perCell = 24;
  o.candidates = 3;
  return o;
}

ContactLibrary::Options ContactLibrary::Options::full() {
  Options o;
  o.cellSize = 0.04;
  o.perCell = 128;
  o.candidates = 4;
  return o;
}

bool ContactLibrary::builtWith(const Options& o) const {
  return cellSize_ == o.cellSize && perCell_ == o.perCell && candidates_ == o.candidates &&
         seed_ == o.seed;
}

std::size_t ContactLibrary::size() const {
  std::size_t count = 0;
  for (int b = 0; b < bodyCount(); ++b) {
    const std::size_t cells = static_cast<std::size_t>(radii_) * heights_;
    count += (offsets_[(b + 1) * cells] - offsets_[b * cells]) / dimensions_[b];
  }
  return count;
}

int ContactLibrary::cellIndex(double radius, double height) const {
  const int i = static_cast<int>(std::lround(radius / cellSize_));
  const int j = static_cast<int>(std::lround((height - heightMin_) / cellSize_));
  if (i < 0 || i >= radii_ || j < 0 || j >= heights_) return -1;
  return i * heights_ + j;
}

const float* ContactLibrary::cell(int body, double radius, double height, int* count) const {
  const int c = cellIndex(radius, height);
  *count = 0;
  if (c < 0) return nullptr;
  const std::size_t slot = static_cast<std::size_t>(body) * radii_ * heights_ + c;
  *count = static_cast<int>((offsets_[slot + 1] - offsets_[slot]) / dimensions_[body]);
  return data_.data() + offsets_[slot];
}

ContactLibrary ContactLibrary::build(const RobotModel& robot, const Options& options) {
  if (!(options.cellSize > 0) || options.perCell < 1 || options.candidates < 1)
    throw Error("contact library: cellSize, perCell and candidates must be positive");
  const ContactSet contacts(robot);
  ContactLibrary lib;
  lib.robotHash_ = robot.hash();
  lib.cellSize_ = options.cellSize;
  lib.perCell_ = options.perCell;
  lib.candidates_ = options.candidates;
  lib.seed_ = options.seed;
  double reach = 0.0;
  std::vector<double> reaches;
  for (int b = 0; b < contacts.bodyCount(); ++b) {
    lib.dimensions_.push_back(contacts.dimension(b));
    reaches.push_back(bodyReach(contacts, b));
    reach = std::max(reach, reaches.back());
  }
  lib.radii_ = static_cast<int>(std::ceil(reach / options.cellSize)) + 1;
  lib.heights_ = 2 * (lib.radii_ - 1) + 1;
  lib.heightMin_ = -(lib.radii_ - 1) * options.cellSize;
  const std::size_t cells = static_cast<std::size_t>(lib.radii_) * lib.heights_;
  const std::size_t slots = cells * contacts.bodyCount();

  // Every (body, cell) slot is independent; its random stream depends only on
  // the seed and the slot, so the library does not depend on the threads.
  std::vector<std::vector<float>> results(slots);
  std::atomic<std::size_t> next{0}, done{0};
  const Eigen::Isometry3d& frame0 = contacts.chain().firstJointFrame();
  const auto work = [&] {
    ContactSet::Workspace ws;
    for (std::size_t slot = next++; slot < slots; slot = next++, ++done) {
      const int b = static_cast<int>(slot / cells);
      const int c = static_cast<int>(slot % cells);
      const double radius = (c / lib.heights_) * options.cellSize;
      const double height = lib.heightMin_ + (c % lib.heights_) * options.cellSize;
      if (std::hypot(radius, height) > reaches[b] + options.cellSize) continue;
      const Sphere point{frame0 * Eigen::Vector3d(radius, 0.0, height), 0.0, -1};
      const int n = contacts.dimension(b);
      std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ull + slot);
      std::vector<ContactSet::Vector> found;
      ContactSet::Vector start(n);
      for (int k = 0; k < options.perCell * options.candidates; ++k) {
        for (int j = 0; j < n; ++j)
          start[j] =
              std::uniform_real_distribution<double>(contacts.lower()[j], contacts.upper()[j])(rng);
        const ContactSet::Projection p = contacts.project(start, start, point, b, ws, 40, 1e-9);
        if (p.converged) found.push_back(p.q);
      }
      for (int i : farthestPoints(found, options.perCell))
        for (int j = 0; j < n; ++j)
          results[slot].push_back(static_cast<float>(found[i][j]));
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, options.threads); ++t)
    pool.emplace_back(work);
  while (done.load() < slots) {
    if (options.progress) options.progress(static_cast<double>(done.load()) / slots);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (std::thread& t : pool)
    t.join();
  if (options.progress) options.progress(1.0);

  lib.offsets_.assign(slots + 1, 0);
  for (std::size_t s = 0; s < slots; ++s)
    lib.offsets_[s + 1] = lib.offsets_[s] + results[s].size();
  lib.data_.reserve(lib.offsets_.back());
  for (const auto& r : results)
    lib.data_.insert(lib.data_.end(), r.begin(), r.end());
  return lib;
}

namespace {

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void putVector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    bytes.append(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
  }
  std::string bytes;
};

/// Reads the file's fields in order, refusing to run past its end.
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  template <class T>
  T get() {
    T v;
    need(sizeof v);
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  template <class T>
  std::vector<T> getVector() {
    const auto n = get<std::uint64_t>();
    if (n > bytes_.size() / sizeof(T))
      fail("is truncated or corrupt (an array is longer than the file)");
    std::vector<T> v(n);
    need(sizeof(T) * n);
    // An empty vector's data() may be null, which memcpy must not get even
    // for no bytes.
    if (n > 0) std::memcpy(v.data(), bytes_.data() + at_, sizeof(T) * n);
    at_ += sizeof(T) * n;
    return v;
  }
  std::size_t position() const { return at_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error("contact library '" + path_ + "' " + why);
  }

 private:
  void need(std::size_t n) const {
    if (at_ + n > bytes_.size()) fail("is truncated");
  }
  const std::string& bytes_;
  std::string path_;
  std::size_t at_ = 0;
};

}  // namespace

void ContactLibrary::save(const std::string& path) const {
  Writer w;
  w.bytes.append(kMagic, sizeof kMagic);
  w.put(kVersion);
  w.put(robotHash_);
  w.put(seed_);
  w.put(perCell_);
  w.put(candidates_);
  w.put(cellSize_);
  w.put(heightMin_);
  w.put(radii_);
  w.put(heights_);
  w.putVector(dimensions_);
  w.putVector(offsets_);
  w.putVector(data_);
  w.put(fnv1a(w.bytes.data(), w.bytes.size()));
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  // Write beside, then rename: a reader never sees half a file.
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(w.bytes.data(), static_cast<std::streamsize>(w.bytes.size()));
    if (!out) throw Error("cannot write contact library '" + path + "'");
  }
  std::filesystem::rename(temporary, path);
}

ContactLibrary ContactLibrary::load(const std::string& path, const RobotModel& robot,
                                    std::uintmax_t maxBytes) {
  const std::string bytes = readFileWithin(path, maxBytes, "contact library");
  Reader r(bytes, path);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    r.fail("is not a contact library file");
  for (std::size_t i = 0; i < sizeof kMagic; ++i)
    r.get<char>();
  const auto version = r.get<std::uint32_t>();
  if (version != kVersion)
    r.fail("has format version " + std::to_string(version) + ", this build reads version " +
           std::to_string(kVersion));
  ContactLibrary lib;
  lib.robotHash_ = r.get<std::uint64_t>();
  if (lib.robotHash_ != robot.hash())
    r.fail("was built for another robot model (hash " + std::to_string(lib.robotHash_) +
           "), not for '" + robot.source() + "' (hash " + std::to_string(robot.hash()) + ")");
  lib.seed_ = r.get<std::uint64_t>();
  lib.perCell_ = r.get<int>();
  lib.candidates_ = r.get<int>();
  lib.cellSize_ = r.get<double>();
  lib.heightMin_ = r.get<double>();
  lib.radii_ = r.get<int>();
  lib.heights_ = r.get<int>();
  lib.dimensions_ = r.getVector<int>();
  lib.offsets_ = r.getVector<std::uint64_t>();
  lib.data_ = r.getVector<float>();
  [[maybe_unused]] const std::size_t body = r.position();
  [[maybe_unused]] const auto checksum = r.get<std::uint64_t>();
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  // A fuzzer cannot forge the checksum: the fuzz build (cmake/Fuzz.cmake)
  // ignores it, so that the checks of the tables below are fuzzed too.
  if (checksum != fnv1a(bytes.data(), body)) r.fail("is corrupt (checksum mismatch)");
#endif
  if (r.position() != bytes.size()) r.fail("has trailing bytes");

  // The checksum only tells that the file is what some writer wrote: cell()
  // and ContactLibraryCdf index the tables with the robot's dimensions, so
  // every table must agree with the robot and with the others.
  const ContactSet contacts(robot);
  const int bodies = contacts.bodyCount();
  if (bodies == 0 || lib.bodyCount() != bodies)
    r.fail("has " + std::to_string(lib.bodyCount()) + " bodies, the robot's contact set " +
           std::to_string(bodies));
  for (int b = 0; b < bodies; ++b)
    if (lib.dimensions_[b] != contacts.dimension(b))
      r.fail("gives body " + std::to_string(b) + " dimension " +
             std::to_string(lib.dimensions_[b]) + ", the robot's is " +
             std::to_string(contacts.dimension(b)));
  if (!(std::isfinite(lib.cellSize_) && lib.cellSize_ > 0) || !std::isfinite(lib.heightMin_) ||
      lib.radii_ < 1 || lib.heights_ < 1 || lib.perCell_ < 1)
    r.fail("has a bad grid (cell size " + std::to_string(lib.cellSize_) + " m, lowest height " +
           std::to_string(lib.heightMin_) + " m, " + std::to_string(lib.radii_) + " x " +
           std::to_string(lib.heights_) + " cells, " + std::to_string(lib.perCell_) + " per cell)");
  const std::size_t cells = static_cast<std::size_t>(lib.radii_) * lib.heights_;
  const std::size_t slots = lib.offsets_.empty() ? 0 : lib.offsets_.size() - 1;
  // By division: cells * bodies of a forged grid can wrap around.
  if (slots == 0 || slots % bodies != 0 || slots / bodies != cells || lib.offsets_.front() != 0 ||
      lib.offsets_.back() != lib.data_.size())
    r.fail("is inconsistent (its offsets do not fit " + std::to_string(cells) + " cells of " +
           std::to_string(bodies) + " bodies and " + std::to_string(lib.data_.size()) + " floats)");
  for (std::size_t slot = 0; slot < slots; ++slot) {
    const int b = static_cast<int>(slot / cells);
    const std::uint64_t from = lib.offsets_[slot], to = lib.offsets_[slot + 1];
    if (to < from || (to - from) % lib.dimensions_[b] != 0 ||
        (to - from) / lib.dimensions_[b] > static_cast<std::uint64_t>(lib.perCell_))
      r.fail("is inconsistent (cell " + std::to_string(slot % cells) + " of body " +
             std::to_string(b) + " runs from float " + std::to_string(from) + " to " +
             std::to_string(to) + ", not up to " + std::to_string(lib.perCell_) +
             " configurations of " + std::to_string(lib.dimensions_[b]) + ")");
  }
  return lib;
}

ContactLibrary ContactLibrary::loadOrBuild(const std::string& path, const RobotModel& robot,
                                           const Options& options, std::ostream& log) {
  if (std::filesystem::exists(path)) {
    try {
      ContactLibrary lib = load(path, robot);
      if (lib.builtWith(options)) {
        log << "contact library: loaded " << path << " (" << lib.size() << " configurations)\n";
        return lib;
      }
      log << "contact library: " << path << " was built with other options; rebuilding\n";
    } catch (const Error& e) {
      log << "contact library: " << e.what() << "; rebuilding\n";
    }
  }
  log << "contact library: building " << path << "\n";
  ContactLibrary lib = build(robot, options);
  lib.save(path);
  return lib;
}

}  // namespace cdf_mppi
