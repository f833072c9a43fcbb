#include "aarvis/calibration/calibration.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace aarvis::calibration {

namespace {

// Input for libyaml: a file or a text, with OpenCV's `%YAML:1.0` first line
// dropped (libyaml wants `%YAML 1.x`; the line carries nothing else).
struct Source {
  std::FILE* file = nullptr;
  const char* text = nullptr;
  std::size_t length = 0;
  std::size_t pos = 0;
  char head[128] = {};
  std::size_t head_len = 0;
  std::size_t head_pos = 0;
  bool started = false;
  bool opencv_header = false;
  std::size_t bytes = 0;   // read from the file so far
  bool too_large = false;  // the file grew past kMaxFileBytes while being read
};

bool is_opencv_header(const char* s, std::size_t n) noexcept {
  return n >= 6 && std::strncmp(s, "%YAML:", 6) == 0;
}

int read_source(void* data, unsigned char* buffer, std::size_t size, std::size_t* size_read) {
  auto* src = static_cast<Source*>(data);
  *size_read = 0;
  if (src->file != nullptr) {
    if (!src->started) {
      src->started = true;
      if (std::fgets(src->head, sizeof src->head, src->file) != nullptr) {
        src->head_len = std::strlen(src->head);
        if (is_opencv_header(src->head, src->head_len)) {
          src->opencv_header = true;
          // Drop the rest of an over-long header line.
          if (std::strchr(src->head, '\n') == nullptr) {
            int c = 0;
            while ((c = std::fgetc(src->file)) != EOF && c != '\n') {
            }
          }
          // Keep its newline, so that libyaml's line numbers are the file's.
          src->head[0] = '\n';
          src->head_len = 1;
        }
      }
    }
    if (src->head_pos < src->head_len) {
      const std::size_t n = std::min(size, src->head_len - src->head_pos);
      std::memcpy(buffer, src->head + src->head_pos, n);
      src->head_pos += n;
      *size_read = n;
      return 1;
    }
    *size_read = std::fread(buffer, 1, size, src->file);
    src->bytes += *size_read;
    if (src->bytes > kMaxFileBytes) {
      src->too_large = true;
      return 0;
    }
    return std::ferror(src->file) == 0 ? 1 : 0;
  }
  if (!src->started) {
    src->started = true;
    if (is_opencv_header(src->text, src->length)) {
      src->opencv_header = true;
      while (src->pos < src->length && src->text[src->pos] != '\n') ++src->pos;
    }
  }
  const std::size_t n = std::min(size, src->length - src->pos);
  std::memcpy(buffer, src->text + src->pos, n);
  src->pos += n;
  *size_read = n;
  return 1;
}

struct Doc {
  yaml_document_t doc{};
  const char* name = "";
  io::ErrorText* error = nullptr;
};

yaml_node_t* node(Doc& d, int id) noexcept { return yaml_document_get_node(&d.doc, id); }

const char* scalar(const yaml_node_t* n) noexcept {
  return reinterpret_cast<const char*>(n->data.scalar.value);
}

// Value of `key` in mapping `map`, or nullptr.
yaml_node_t* find(Doc& d, const yaml_node_t* map, const char* key) noexcept {
  if (map == nullptr || map->type != YAML_MAPPING_NODE) return nullptr;
  for (yaml_node_pair_t* p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; ++p) {
    const yaml_node_t* k = node(d, p->key);
    if (k != nullptr && k->type == YAML_SCALAR_NODE && std::strcmp(scalar(k), key) == 0) {
      return node(d, p->value);
    }
  }
  return nullptr;
}

CalibrationStatus missing(Doc& d, const char* key) noexcept {
  d.error->set("%s: missing key '%s'", d.name, key);
  return CalibrationStatus::MissingKey;
}

// A finite number from a scalar node.
CalibrationStatus number(Doc& d, const yaml_node_t* n, const char* key, double& v) noexcept {
  if (n == nullptr) return missing(d, key);
  if (n->type != YAML_SCALAR_NODE) {
    d.error->set("%s: key '%s' is not a number", d.name, key);
    return CalibrationStatus::BadValue;
  }
  const char* s = scalar(n);
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE) {
    d.error->set("%s: key '%s' is not a number ('%s')", d.name, key, s);
    return CalibrationStatus::BadValue;
  }
  if (!std::isfinite(v)) {
    d.error->set("%s: key '%s' is not finite ('%s')", d.name, key, s);
    return CalibrationStatus::BadValue;
  }
  return CalibrationStatus::Ok;
}

CalibrationStatus positive_int(Doc& d, const yaml_node_t* map, const char* key, const char* label,
                               int& v) noexcept {
  double x = 0;
  const CalibrationStatus s = number(d, find(d, map, key), label, x);
  if (s != CalibrationStatus::Ok) return s;
  if (!(x >= 1.0 && x <= 1e6) || x != std::floor(x)) {
    d.error->set("%s: key '%s' must be a positive integer (got %g)", d.name, label, x);
    return CalibrationStatus::BadValue;
  }
  v = static_cast<int>(x);
  return CalibrationStatus::Ok;
}

constexpr int kMaxMatrix = 16;

// A {rows, cols, [dt,] data} matrix. OpenCV requires dt (d or f).
CalibrationStatus matrix(Doc& d, const yaml_node_t* root, const char* key, bool opencv,
                         double (&vals)[kMaxMatrix], int& rows, int& cols) noexcept {
  const yaml_node_t* m = find(d, root, key);
  if (m == nullptr) return missing(d, key);
  if (m->type != YAML_MAPPING_NODE) {
    d.error->set("%s: key '%s' is not a matrix {rows, cols, data}", d.name, key);
    return CalibrationStatus::BadValue;
  }
  char label[96];
  (void)std::snprintf(label, sizeof label, "%s.rows", key);
  CalibrationStatus s = positive_int(d, m, "rows", label, rows);
  if (s != CalibrationStatus::Ok) return s;
  (void)std::snprintf(label, sizeof label, "%s.cols", key);
  s = positive_int(d, m, "cols", label, cols);
  if (s != CalibrationStatus::Ok) return s;
  if (opencv) {
    const yaml_node_t* dt = find(d, m, "dt");
    (void)std::snprintf(label, sizeof label, "%s.dt", key);
    if (dt == nullptr) return missing(d, label);
    if (dt->type != YAML_SCALAR_NODE ||
        (std::strcmp(scalar(dt), "d") != 0 && std::strcmp(scalar(dt), "f") != 0)) {
      d.error->set("%s: key '%s' must be d or f", d.name, label);
      return CalibrationStatus::BadValue;
    }
  }
  const yaml_node_t* data = find(d, m, "data");
  (void)std::snprintf(label, sizeof label, "%s.data", key);
  if (data == nullptr) return missing(d, label);
  if (data->type != YAML_SEQUENCE_NODE) {
    d.error->set("%s: key '%s' is not a list of numbers", d.name, label);
    return CalibrationStatus::BadValue;
  }
  const long n = data->data.sequence.items.top - data->data.sequence.items.start;
  if (n != static_cast<long>(rows) * cols || n > kMaxMatrix) {
    d.error->set("%s: key '%s' has %ld values, %s.rows x %s.cols = %d x %d", d.name, label, n, key,
                 key, rows, cols);
    return CalibrationStatus::BadValue;
  }
  for (long i = 0; i < n; ++i) {
    (void)std::snprintf(label, sizeof label, "%s.data[%ld]", key, i);
    s = number(d, node(d, data->data.sequence.items.start[i]), label, vals[i]);
    if (s != CalibrationStatus::Ok) return s;
  }
  return CalibrationStatus::Ok;
}

// `bytes` is the size, or only what was read of a file that grew.
CalibrationStatus too_large(const char* name, std::size_t bytes, bool grew,
                            io::ErrorText& error) noexcept {
  error.set("%s: %s%zu bytes, over the %zu-byte limit of a calibration file", name,
            grew ? "grew past " : "", bytes, kMaxFileBytes);
  return CalibrationStatus::TooLarge;
}

CalibrationStatus parse_failure(const yaml_parser_t& parser, const Source& src, const char* name,
                                io::ErrorText& error) noexcept {
  if (src.too_large) return too_large(name, src.bytes, true, error);
  error.set("%s: YAML error at line %zu, column %zu: %s", name, parser.problem_mark.line + 1,
            parser.problem_mark.column + 1, parser.problem != nullptr ? parser.problem : "?");
  return CalibrationStatus::ParseError;
}

// Pass 1, events only, before yaml_parser_load builds a document: bounds
// the nesting depth (libyaml's scanner re-checks every open flow level at
// each token, so a deep `[[[[...` costs time quadratic in its depth) and
// the document count (yaml_parser_load would read the first, silently).
CalibrationStatus check_structure(Source& src, const char* name, io::ErrorText& error) noexcept {
  yaml_parser_t parser;
  if (yaml_parser_initialize(&parser) == 0) {
    error.set("%s: cannot initialise the YAML parser", name);
    return CalibrationStatus::ParseError;
  }
  yaml_parser_set_input(&parser, read_source, &src);
  // Bounds the loop: libyaml makes a few events per token (a key with an
  // empty value: key, null value; a dedent: the ends of the mappings it
  // closes, each opened by a token), and a token takes at least a character.
  constexpr std::size_t kMaxEvents = 8 * kMaxFileBytes + 16;
  CalibrationStatus s = CalibrationStatus::ParseError;
  error.set("%s: more YAML events than a %zu-byte file can hold", name, kMaxFileBytes);
  int depth = 0;
  int documents = 0;
  for (std::size_t i = 0; i < kMaxEvents; ++i) {
    yaml_event_t event;
    if (yaml_parser_parse(&parser, &event) == 0) {
      s = parse_failure(parser, src, name, error);
      break;
    }
    const yaml_event_type_t type = event.type;
    const std::size_t line = event.start_mark.line + 1;
    yaml_event_delete(&event);
    if (type == YAML_STREAM_END_EVENT) {
      s = CalibrationStatus::Ok;
      break;
    }
    if (type == YAML_DOCUMENT_START_EVENT && ++documents > 1) {
      error.set("%s:%zu: a second YAML document; a calibration file holds one", name, line);
      break;
    }
    if (type == YAML_SEQUENCE_START_EVENT || type == YAML_MAPPING_START_EVENT) {
      if (++depth > kMaxDepth) {
        error.set("%s:%zu: nested deeper than %d levels", name, line, kMaxDepth);
        s = CalibrationStatus::TooLarge;
        break;
      }
    } else if (type == YAML_SEQUENCE_END_EVENT || type == YAML_MAPPING_END_EVENT) {
      --depth;
    }
  }
  yaml_parser_delete(&parser);
  if (s == CalibrationStatus::Ok) error.clear();
  return s;
}

bool same_scalar(const yaml_node_t* a, const yaml_node_t* b) noexcept {
  return a->data.scalar.length == b->data.scalar.length &&
         std::memcmp(a->data.scalar.value, b->data.scalar.value, a->data.scalar.length) == 0;
}

// No mapping anywhere in the file may repeat a key: find() would take the
// first silently, and YAML itself requires keys to be unique. kMaxKeys per
// mapping bounds the pairwise search.
CalibrationStatus check_keys(Doc& d) noexcept {
  for (const yaml_node_t* m = d.doc.nodes.start; m < d.doc.nodes.top; ++m) {
    if (m->type != YAML_MAPPING_NODE) continue;
    const yaml_node_pair_t* begin = m->data.mapping.pairs.start;
    const yaml_node_pair_t* end = m->data.mapping.pairs.top;
    if (end - begin > kMaxKeys) {
      d.error->set("%s:%zu: a mapping of %ld keys (at most %d)", d.name, m->start_mark.line + 1,
                   static_cast<long>(end - begin), kMaxKeys);
      return CalibrationStatus::TooLarge;
    }
    for (const yaml_node_pair_t* p = begin; p < end; ++p) {
      const yaml_node_t* kp = node(d, p->key);
      if (kp == nullptr || kp->type != YAML_SCALAR_NODE) continue;
      for (const yaml_node_pair_t* o = begin; o < p; ++o) {
        const yaml_node_t* ko = node(d, o->key);
        if (ko == nullptr || ko->type != YAML_SCALAR_NODE || !same_scalar(kp, ko)) continue;
        d.error->set("%s:%zu: duplicate key '%s' (first at line %zu)", d.name,
                     kp->start_mark.line + 1, scalar(kp), ko->start_mark.line + 1);
        return CalibrationStatus::DuplicateKey;
      }
    }
  }
  return CalibrationStatus::Ok;
}

CalibrationStatus interpret(Doc& d, bool opencv_header, pose::CameraIntrinsics& out,
                            CalibrationFormat* format) noexcept {
  const yaml_node_t* root = yaml_document_get_root_node(&d.doc);
  if (root == nullptr || root->type != YAML_MAPPING_NODE) {
    d.error->set("%s: not a YAML mapping of calibration keys", d.name);
    return CalibrationStatus::ParseError;
  }
  const yaml_node_t* km = find(d, root, "camera_matrix");
  const bool tagged =
      km != nullptr && km->tag != nullptr &&
      std::strstr(reinterpret_cast<const char*>(km->tag), "opencv-matrix") != nullptr;
  const bool opencv = opencv_header || tagged;
  pose::CameraIntrinsics k;
  CalibrationStatus s = positive_int(d, root, "image_width", "image_width", k.width);
  if (s != CalibrationStatus::Ok) return s;
  s = positive_int(d, root, "image_height", "image_height", k.height);
  if (s != CalibrationStatus::Ok) return s;

  double K[kMaxMatrix] = {};
  int rows = 0;
  int cols = 0;
  s = matrix(d, root, "camera_matrix", opencv, K, rows, cols);
  if (s != CalibrationStatus::Ok) return s;
  if (rows != 3 || cols != 3) {
    d.error->set("%s: key 'camera_matrix' is %dx%d, not 3x3", d.name, rows, cols);
    return CalibrationStatus::BadValue;
  }
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0) {
    d.error->set("%s: key 'camera_matrix' is not upper triangular [fx s cx; 0 fy cy; 0 0 1]",
                 d.name);
    return CalibrationStatus::BadValue;
  }
  if (K[0] == 0.0 || K[4] == 0.0 || K[8] == 0.0) {
    d.error->set("%s: key 'camera_matrix' is singular (fx = %g, fy = %g, K[2][2] = %g)", d.name,
                 K[0], K[4], K[8]);
    return CalibrationStatus::Singular;
  }
  const double k22 = K[8];  // OpenCV and ROS write 1; a scaled K is normalised
  for (int i = 0; i < 9; ++i) K[i] /= k22;
  if (!(K[0] > 0.0) || !(K[4] > 0.0)) {
    d.error->set("%s: key 'camera_matrix' has a negative focal length (fx = %g, fy = %g)", d.name,
                 K[0], K[4]);
    return CalibrationStatus::BadValue;
  }
  if (std::fabs(K[1]) > 1e-9 * K[0]) {
    d.error->set("%s: key 'camera_matrix' has skew %g; the camera model has none", d.name, K[1]);
    return CalibrationStatus::Unsupported;
  }
  k.fx = K[0];
  k.cx = K[2];
  k.fy = K[4];
  k.cy = K[5];

  const yaml_node_t* model = find(d, root, "distortion_model");
  if (model != nullptr) {
    if (model->type != YAML_SCALAR_NODE ||
        (std::strcmp(scalar(model), "plumb_bob") != 0 &&
         std::strcmp(scalar(model), "rational_polynomial") != 0)) {
      d.error->set(
          "%s: key 'distortion_model' is '%s'; only plumb_bob (k1, k2, p1, p2, k3) is supported",
          d.name, model->type == YAML_SCALAR_NODE ? scalar(model) : "?");
      return CalibrationStatus::Unsupported;
    }
  }
  double D[kMaxMatrix] = {};
  s = matrix(d, root, "distortion_coefficients", opencv, D, rows, cols);
  if (s != CalibrationStatus::Ok) return s;
  const int n = rows * cols;
  if (rows != 1 && cols != 1) {
    d.error->set("%s: key 'distortion_coefficients' is %dx%d, not a vector", d.name, rows, cols);
    return CalibrationStatus::BadValue;
  }
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    d.error->set("%s: key 'distortion_coefficients' has %d values (4, 5, 8, 12 or 14 expected)",
                 d.name, n);
    return CalibrationStatus::BadValue;
  }
  for (int i = 5; i < n; ++i) {
    if (D[i] != 0.0) {
      d.error->set(
          "%s: key 'distortion_coefficients[%d]' is %g: only (k1, k2, p1, p2, k3) is supported",
          d.name, i, D[i]);
      return CalibrationStatus::Unsupported;
    }
  }
  k.k1 = D[0];
  k.k2 = D[1];
  k.p1 = D[2];
  k.p2 = D[3];
  k.k3 = n >= 5 ? D[4] : 0.0;
  s = check_intrinsics(k, d.name, *d.error);
  if (s != CalibrationStatus::Ok) return s;
  out = k;
  if (format != nullptr)
    *format = opencv ? CalibrationFormat::OpenCv : CalibrationFormat::RosCameraInfo;
  return CalibrationStatus::Ok;
}

// Reads `file` (or else `text`) twice: check_structure, then the document.
CalibrationStatus load(std::FILE* file, const char* text, std::size_t length, const char* name,
                       pose::CameraIntrinsics& out, io::ErrorText& error,
                       CalibrationFormat* format) noexcept {
  Source first;
  first.file = file;
  first.text = text;
  first.length = length;
  CalibrationStatus s = check_structure(first, name, error);
  if (s != CalibrationStatus::Ok) return s;
  if (file != nullptr && std::fseek(file, 0, SEEK_SET) != 0) {
    error.set("%s: cannot read it again: %s", name, std::strerror(errno));
    return CalibrationStatus::OpenFailed;
  }
  Source src;
  src.file = file;
  src.text = text;
  src.length = length;
  yaml_parser_t parser;
  if (yaml_parser_initialize(&parser) == 0) {
    error.set("%s: cannot initialise the YAML parser", name);
    return CalibrationStatus::ParseError;
  }
  yaml_parser_set_input(&parser, read_source, &src);
  Doc d;
  d.name = name;
  d.error = &error;
  if (yaml_parser_load(&parser, &d.doc) == 0) {
    s = parse_failure(parser, src, name, error);
    yaml_parser_delete(&parser);
    return s;
  }
  s = check_keys(d);
  if (s == CalibrationStatus::Ok) s = interpret(d, src.opencv_header, out, format);
  yaml_document_delete(&d.doc);
  yaml_parser_delete(&parser);
  return s;
}

// A double that reads back bit-exact and as a real (with a '.' or exponent).
void put_real(std::FILE* f, double v) noexcept {
  char b[40];
  (void)std::snprintf(b, sizeof b, "%.17g", v);
  if (std::strpbrk(b, ".eEn") == nullptr) (void)std::strncat(b, ".", sizeof b - std::strlen(b) - 1);
  (void)std::fputs(b, f);
}

}  // namespace

const char* to_string(CalibrationStatus s) noexcept {
  switch (s) {
    case CalibrationStatus::Ok:
      return "ok";
    case CalibrationStatus::OpenFailed:
      return "cannot open file";
    case CalibrationStatus::ParseError:
      return "YAML parse error";
    case CalibrationStatus::MissingKey:
      return "missing key";
    case CalibrationStatus::BadValue:
      return "bad value";
    case CalibrationStatus::Unsupported:
      return "unsupported camera model";
    case CalibrationStatus::Singular:
      return "singular camera matrix";
    case CalibrationStatus::WriteFailed:
      return "write failed";
    case CalibrationStatus::DuplicateKey:
      return "duplicate key";
    case CalibrationStatus::TooLarge:
      return "input too large or too deep";
    case CalibrationStatus::Implausible:
      return "implausible calibration";
  }
  return "unknown calibration status";
}

CalibrationStatus load_calibration(const char* path, pose::CameraIntrinsics& out,
                                   io::ErrorText& error, CalibrationFormat* format) noexcept {
  error.clear();
  // O_NONBLOCK: opening a FIFO would otherwise wait for a writer, forever.
  // It changes nothing for the regular file that is then the only thing read.
  const int fd = ::open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // NOLINT(*-vararg)
  if (fd < 0) {
    error.set("%s: cannot open: %s", path, std::strerror(errno));
    return CalibrationStatus::OpenFailed;
  }
  struct stat st = {};
  if (::fstat(fd, &st) != 0) {
    error.set("%s: cannot stat: %s", path, std::strerror(errno));
    (void)::close(fd);
    return CalibrationStatus::OpenFailed;
  }
  if (!S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) {
      error.set("%s: is a directory, not a file", path);
    } else {
      error.set("%s: is not a regular file (a FIFO, socket or device)", path);
    }
    (void)::close(fd);
    return CalibrationStatus::OpenFailed;
  }
  if (static_cast<std::size_t>(st.st_size) > kMaxFileBytes) {
    (void)::close(fd);
    return too_large(path, static_cast<std::size_t>(st.st_size), false, error);
  }
  std::FILE* f = ::fdopen(fd, "rb");
  if (f == nullptr) {
    error.set("%s: cannot open: %s", path, std::strerror(errno));
    (void)::close(fd);
    return CalibrationStatus::OpenFailed;
  }
  const CalibrationStatus s = load(f, nullptr, 0, path, out, error, format);
  (void)std::fclose(f);
  return s;
}

CalibrationStatus load_calibration_text(const char* text, std::size_t length, const char* name,
                                        pose::CameraIntrinsics& out, io::ErrorText& error,
                                        CalibrationFormat* format) noexcept {
  error.clear();
  if (length > kMaxFileBytes) return too_large(name, length, false, error);
  return load(nullptr, text != nullptr ? text : "", text != nullptr ? length : 0, name, out, error,
              format);
}

CalibrationStatus write_opencv_calibration(const char* path, const pose::CameraIntrinsics& k,
                                           io::ErrorText& error) noexcept {
  error.clear();
  {
    io::ErrorText why;
    const CalibrationStatus s = check_intrinsics(k, path, why);
    if (s != CalibrationStatus::Ok) {
      error.set("refusing to write %s", why.c_str());
      return s;
    }
  }
  std::FILE* f = std::fopen(path, "wb");
  if (f == nullptr) {
    error.set("%s: cannot open for writing: %s", path, std::strerror(errno));
    return CalibrationStatus::OpenFailed;
  }
  (void)std::fprintf(f, "%%YAML:1.0\n---\nimage_width: %d\nimage_height: %d\n", k.width, k.height);
  (void)std::fputs("camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ ",
                   f);
  const double K[9] = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
  for (int i = 0; i < 9; ++i) {
    put_real(f, K[i]);
    (void)std::fputs(i < 8 ? ", " : " ]\n", f);
  }
  (void)std::fputs(
      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ ", f);
  const double D[5] = {k.k1, k.k2, k.p1, k.p2, k.k3};
  for (int i = 0; i < 5; ++i) {
    put_real(f, D[i]);
    (void)std::fputs(i < 4 ? ", " : " ]\n", f);
  }
  const bool bad = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || bad) {
    error.set("%s: write failed", path);
    return CalibrationStatus::WriteFailed;
  }
  return CalibrationStatus::Ok;
}

}  // namespace aarvis::calibration
