#include "readings_split.hpp"

#include <sys/mman.h>

#include <charconv>
#include <cmath>
#include <new>

#include "text_input.hpp"

namespace accelbench::study::detail {

// The numbers are std::from_chars's on the characters parse_number would see (the field without
// its blanks), so the values are the general path's; a '+' sign, NaN, infinity, out-of-range
// numbers and every other irregularity are left to the general path.
bool euroc_fast_row(std::string_view t, const ReadOptions& opt, const std::int64_t* prev_t_ns,
                    std::int64_t& t_ns, Vec3& w, Vec3& a) {
  const char* p = t.data();
  const char* const end = p + t.size();
  const auto blanks = [&] {
    while (p != end && (*p == ' ' || *p == '\t')) ++p;
  };
  // After a field: blanks, the comma, the next field's leading blanks.
  const auto comma = [&] {
    blanks();
    if (p == end || *p != ',') return false;
    ++p;
    blanks();
    return true;
  };
  const auto number = [&](double& v) {
    const auto res = std::from_chars(p, end, v);
    if (res.ec != std::errc() || res.ptr == p || !std::isfinite(v)) return false;
    p = res.ptr;
    return true;
  };
  // A gyro value not kept is only checked: a plain decimal ('-', digits, '.' and digits, 'e' and
  // at most two digits), at most 100 digits, is one from_chars reads as a finite number within
  // 1e±199, so it is not converted; anything else is converted after all (or left to the
  // general path).
  const auto plain = [&] {
    const char* q = p;
    if (q != end && *q == '-') ++q;
    const char* const digits = q;
    while (q != end && *q >= '0' && *q <= '9') ++q;
    if (q == digits) return false;
    if (q != end && *q == '.') {
      const char* const frac = ++q;
      while (q != end && *q >= '0' && *q <= '9') ++q;
      if (q == frac) return false;
    }
    if (q - digits > 101) return false;
    if (q != end && (*q == 'e' || *q == 'E')) {
      ++q;
      if (q != end && (*q == '+' || *q == '-')) ++q;
      const char* const exp = q;
      while (q != end && *q >= '0' && *q <= '9') ++q;
      if (q == exp || q - exp > 2) return false;
    }
    p = q;
    return true;
  };
  blanks();
  const auto ts = std::from_chars(p, end, t_ns, 10);
  if (ts.ec != std::errc() || ts.ptr == p) return false;
  p = ts.ptr;
  for (Eigen::Index i = 0; i < 3; ++i)
    if (!comma() || !((!opt.keep_gyro && plain()) || number(w(i)))) return false;
  for (Eigen::Index i = 0; i < 3; ++i) {
    if (!comma() || !number(a(i))) return false;
    a(i) *= opt.unit_mps2;
    if (!(std::abs(a(i)) <= kMaxReadingMagnitude)) return false;
  }
  blanks();
  if (p != end) return false;
  return !prev_t_ns || t_ns > *prev_t_ns || opt.rate_hz > 0;
}

TailPart::TailPart(const std::string& path, std::uint64_t cut, const ReadOptions& opt)
    : path_(path), cut_(cut), opt_(opt) {
  thread_ = std::thread([this] { run(); });
}

TailPart::~TailPart() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool TailPart::finish() {
  if (thread_.joinable()) thread_.join();
  return ok_;
}

void TailPart::run() {
  constexpr std::size_t kBlockRows = std::size_t{1} << 16;
  try {
    LineReader in(path_, cut_, UINT64_MAX, 0);
    std::string_view line;
    const std::int64_t* prev = nullptr;
    Block* b = nullptr;
    while (in.next(line)) {
      const std::string_view t = trim(line);
      if (t.empty() || t[0] == '#') continue;
      if (!b || b->t.size() == kBlockRows) {
        if (stop_) return;
        b = &blocks_.emplace_back();
        b->t.reserve(kBlockRows);
        b->y.reserve(kBlockRows);
        if (opt_.keep_gyro) b->gyro.reserve(kBlockRows);
      }
      std::int64_t t_ns = 0;
      Vec3 w, a;
      if (!euroc_fast_row(t, opt_, prev, t_ns, w, a)) return;
      b->t.push_back(t_ns);
      b->y.push_back(a);
      if (opt_.keep_gyro) b->gyro.push_back(w);
      prev = &b->t.back();
      ++rows_;
    }
    ok_ = true;
  } catch (...) {
    ok_ = false;  // the caller reads the part itself and meets the error there
  }
}

void TailPart::move_into(Recording& rec) {
  model::Readings& r = rec.readings;
  const std::size_t total = r.t_ns.size() + rows_;
  if (r.t_ns.capacity() < total) {
    r.t_ns.reserve(total);
    r.y_mps2.reserve(total);
  }
  if (opt_.keep_gyro && rec.gyro_radps.capacity() < total) rec.gyro_radps.reserve(total);
  for (Block& b : blocks_) {
    r.t_ns.insert(r.t_ns.end(), b.t.begin(), b.t.end());
    r.y_mps2.insert(r.y_mps2.end(), b.y.begin(), b.y.end());
    if (opt_.keep_gyro) rec.gyro_radps.insert(rec.gyro_radps.end(), b.gyro.begin(), b.gyro.end());
    b = Block{};
  }
  blocks_.clear();
  rows_ = 0;
}

template <class T>
T* TailPart::Pages<T>::allocate(std::size_t n) {
  void* p = ::mmap(nullptr, n * sizeof(T), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  return static_cast<T*>(p);
}

template <class T>
void TailPart::Pages<T>::deallocate(T* p, std::size_t n) {
  ::munmap(p, n * sizeof(T));
}

template struct TailPart::Pages<std::int64_t>;
template struct TailPart::Pages<Vec3>;

}  // namespace accelbench::study::detail
