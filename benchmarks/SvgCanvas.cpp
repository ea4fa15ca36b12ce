#include "SvgCanvas.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::bench {

namespace {

/// Coordinates to 0.1 px: finer than any screen shows, and short.
std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", v);
  return buffer;
}

std::string point(const Eigen::Vector2d& p) {
  return num(p.x()) + "," + num(p.y());
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (std::uint8_t(bytes[i]) << 16) | (std::uint8_t(bytes[i + 1]) << 8) |
                       std::uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k)
      out += digits[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {  // one or two bytes left: pad to four digits
    const bool two = i + 1 < bytes.size();
    const unsigned v = (std::uint8_t(bytes[i]) << 16) | (two ? std::uint8_t(bytes[i + 1]) << 8 : 0);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += two ? digits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void putBigEndian(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out += char((v >> shift) & 0xff);
}

/// A PNG chunk: length, type, data, CRC of type and data.
void putChunk(std::string& png, const char* type, const std::string& data) {
  putBigEndian(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = type + data;
  png += body;
  putBigEndian(png, crc32(0L, reinterpret_cast<const Bytef*>(body.data()), body.size()));
}

/// The raster as an 8-bit RGB PNG: every row unfiltered, deflated by zlib.
std::string encodePng(const SvgCanvas::Raster& raster) {
  if (raster.width <= 0 || raster.height <= 0 ||
      raster.pixels.size() != std::size_t(raster.width) * raster.height)
    throw Error("raster: pixel count does not match its size");
  std::string rows;
  rows.reserve((3 * raster.width + 1) * raster.height);
  for (int y = 0; y < raster.height; ++y) {
    rows += '\0';  // filter type "none": deflate alone does as well on a colour map
    for (int x = 0; x < raster.width; ++x) {
      const Rgb& c = raster.pixels[y * raster.width + x];
      rows += char(c.r);
      rows += char(c.g);
      rows += char(c.b);
    }
  }
  uLongf size = compressBound(rows.size());
  std::string deflated(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(&deflated[0]), &size,
                reinterpret_cast<const Bytef*>(rows.data()), rows.size(), 9) != Z_OK)
    throw Error("raster: zlib failed to compress the image");
  deflated.resize(size);

  std::string header;
  putBigEndian(header, raster.width);
  putBigEndian(header, raster.height);
  header +=
      std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, no filter, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  putChunk(png, "IHDR", header);
  putChunk(png, "IDAT", deflated);
  putChunk(png, "IEND", "");
  return png;
}

std::string paint(const SvgCanvas::Style& s) {
  std::string out =
      " stroke=\"" + s.stroke + "\" fill=\"" + s.fill + "\" stroke-width=\"" + num(s.width) + "\"";
  if (s.opacity < 1.0) out += " opacity=\"" + num(s.opacity) + "\"";
  if (!s.dash.empty()) out += " stroke-dasharray=\"" + s.dash + "\"";
  if (s.round) out += " stroke-linecap=\"round\" stroke-linejoin=\"round\"";
  return out;
}

/// `geometry` (an element without its paint) in `style`, over its halo if any.
std::string painted(const std::string& geometry, const SvgCanvas::Style& style) {
  std::string out;
  if (!style.halo.empty()) {
    SvgCanvas::Style halo = style;
    halo.stroke = style.halo;
    halo.fill = "none";
    halo.width = style.width + 3.0;
    halo.dash.clear();
    halo.round = true;
    out += geometry + paint(halo) + "/>\n";
  }
  return out + geometry + paint(style) + "/>\n";
}

std::string pathOf(const std::vector<Eigen::Vector2d>& pixels, bool closed) {
  std::string d;
  for (std::size_t i = 0; i < pixels.size(); ++i)
    d += (i ? " L" : "M") + point(pixels[i]);
  return closed ? d + " Z" : d;
}

}  // namespace

std::string Rgb::hex() const {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", r, g, b);
  return buffer;
}

Rgb viridis(double t) {
  // Matplotlib's viridis at t = 0, 0.1, ..., 1; linear in between.
  static const Rgb table[] = {{68, 1, 84},    {72, 36, 117},  {65, 68, 135},  {53, 95, 141},
                              {42, 120, 142}, {33, 145, 140}, {34, 168, 132}, {68, 191, 112},
                              {122, 209, 81}, {189, 223, 38}, {253, 231, 37}};
  const double x = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 10.0;
  const int i = std::min(static_cast<int>(x), 9);
  const double f = x - i;
  const auto mix = [f](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + f * (b - a)));
  };
  return {mix(table[i].r, table[i + 1].r), mix(table[i].g, table[i + 1].g),
          mix(table[i].b, table[i + 1].b)};
}

Eigen::Vector2d SvgCanvas::Panel::toPixel(const Eigen::Vector2d& p) const {
  return {left + (p.x() - xMin) * pixelsPerUnitX(), top + (yMax - p.y()) * pixelsPerUnitY()};
}

SvgCanvas::SvgCanvas(int width, int height, const std::string& background)
    : width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw Error("SvgCanvas: the size must be positive");
  append("<rect width=\"100%\" height=\"100%\" fill=\"" + background + "\"/>\n");
}

void SvgCanvas::setSize(int width, int height) {
  if (width <= 0 || height <= 0) throw Error("SvgCanvas: the size must be positive");
  width_ = width;
  height_ = height;
}

void SvgCanvas::append(const std::string& element) {
  body_ += element;
}

void SvgCanvas::line(const Panel& panel, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     const Style& style) {
  polyline(panel, {a, b}, style);
}

void SvgCanvas::polyline(const Panel& panel, const std::vector<Eigen::Vector2d>& points,
                         const Style& style) {
  if (points.empty()) return;
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector2d& p : points)
    pixels.push_back(panel.toPixel(p));
  append(painted("<path d=\"" + pathOf(pixels, false) + "\"", style));
}

void SvgCanvas::segments(const Panel& panel,
                         const std::vector<std::array<Eigen::Vector2d, 2>>& segments,
                         const Style& style) {
  if (segments.empty()) return;
  std::string d;
  for (const auto& s : segments)
    d += "M" + point(panel.toPixel(s[0])) + " L" + point(panel.toPixel(s[1])) + " ";
  append(painted("<path d=\"" + d + "\"", style));
}

void SvgCanvas::polygon(const Panel& panel, const std::vector<Eigen::Vector2d>& points,
                        const Style& style) {
  if (points.empty()) return;
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector2d& p : points)
    pixels.push_back(panel.toPixel(p));
  append(painted("<path d=\"" + pathOf(pixels, true) + "\"", style));
}

void SvgCanvas::circle(const Panel& panel, const Eigen::Vector2d& centre, double radius,
                       const Style& style) {
  const Eigen::Vector2d c = panel.toPixel(centre);
  append(painted("<ellipse cx=\"" + num(c.x()) + "\" cy=\"" + num(c.y()) + "\" rx=\"" +
                     num(radius * panel.pixelsPerUnitX()) + "\" ry=\"" +
                     num(radius * panel.pixelsPerUnitY()) + "\"",
                 style));
}

void SvgCanvas::marker(const Panel& panel, const Eigen::Vector2d& at, Marker shape, double size,
                       const Style& style) {
  const Eigen::Vector2d c = panel.toPixel(at);
  const double r = size / 2.0;
  std::vector<Eigen::Vector2d> corners;  // in pixels, for the polygonal markers
  switch (shape) {
    case Marker::Circle:
      append(painted(
          "<circle cx=\"" + num(c.x()) + "\" cy=\"" + num(c.y()) + "\" r=\"" + num(r) + "\"",
          style));
      return;
    case Marker::Cross:
      append(painted("<path d=\"M" + point(c + Eigen::Vector2d(-r, -r)) + " L" +
                         point(c + Eigen::Vector2d(r, r)) + " M" +
                         point(c + Eigen::Vector2d(-r, r)) + " L" +
                         point(c + Eigen::Vector2d(r, -r)) + "\"",
                     style));
      return;
    case Marker::Square:
      for (const Eigen::Vector2d& u : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                       Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)})
        corners.push_back(c + 0.8 * r * u);  // a square looks larger than a circle of its width
      break;
    case Marker::Diamond:
      for (const Eigen::Vector2d& u : {Eigen::Vector2d(0, -1), Eigen::Vector2d(1, 0),
                                       Eigen::Vector2d(0, 1), Eigen::Vector2d(-1, 0)})
        corners.push_back(c + r * u);
      break;
    case Marker::Star:
      for (int k = 0; k < 10; ++k) {  // points and notches in turn
        const double a = M_PI * k / 5.0, reach = k % 2 ? 0.45 * r : r;
        corners.push_back(c + reach * Eigen::Vector2d(std::sin(a), -std::cos(a)));
      }
      break;
  }
  append(painted("<path d=\"" + pathOf(corners, true) + "\"", style));
}

void SvgCanvas::image(const Panel& panel, const Raster& raster) {
  append("<image x=\"" + num(panel.left) + "\" y=\"" + num(panel.top) + "\" width=\"" +
         num(panel.width) + "\" height=\"" + num(panel.height) +
         "\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64," +
         base64(encodePng(raster)) + "\"/>\n");
}

void SvgCanvas::text(double x, double y, const std::string& text, const Font& font) {
  static const char* anchors[] = {"start", "middle", "end"};
  std::string element = "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" +
                        num(font.size) + "\" fill=\"" + font.colour + "\" text-anchor=\"" +
                        anchors[static_cast<int>(font.anchor)] + "\"";
  if (font.bold) element += " font-weight=\"bold\"";
  if (font.rotation != 0.0)
    element += " transform=\"rotate(" + num(font.rotation) + " " + num(x) + " " + num(y) + ")\"";
  append(element + ">" + escape(text) + "</text>\n");
}

void SvgCanvas::frame(const Panel& panel, const Style& style) {
  append(painted("<rect x=\"" + num(panel.left) + "\" y=\"" + num(panel.top) + "\" width=\"" +
                     num(panel.width) + "\" height=\"" + num(panel.height) + "\"",
                 style));
}

void SvgCanvas::frame(const Panel& panel) {
  frame(panel, Style());
}

void SvgCanvas::axis(const Panel& panel, Side side, const std::vector<Tick>& ticks,
                     const std::string& label, double fontSize) {
  const double tickLength = 5.0, gap = 3.0;
  const bool vertical = side == Side::Left || side == Side::Right;
  const double sign = side == Side::Left || side == Side::Top ? -1.0 : 1.0;
  const double edge = side == Side::Left     ? panel.left
                      : side == Side::Right  ? panel.left + panel.width
                      : side == Side::Bottom ? panel.top + panel.height
                                             : panel.top;
  Style tickStyle;
  double widest = 0.0;  // of the tick labels, to place the axis label beyond them
  Font font;
  font.size = fontSize;
  for (const Tick& tick : ticks) {
    // The tick's pixel along the side: x for a horizontal axis, y for a vertical one.
    const Eigen::Vector2d at = panel.toPixel({tick.value, tick.value});
    const double along = vertical ? at.y() : at.x();
    const double out = edge + sign * tickLength;
    if (vertical) {
      append(painted(
          "<path d=\"M" + num(edge) + "," + num(along) + " L" + num(out) + "," + num(along) + "\"",
          tickStyle));
      font.anchor = side == Side::Left ? Font::Anchor::End : Font::Anchor::Start;
      text(out + sign * gap, along + 0.35 * fontSize, tick.label, font);
    } else {
      append(painted(
          "<path d=\"M" + num(along) + "," + num(edge) + " L" + num(along) + "," + num(out) + "\"",
          tickStyle));
      font.anchor = Font::Anchor::Middle;
      text(along, side == Side::Bottom ? out + gap + fontSize : out - gap, tick.label, font);
    }
    widest = std::max(widest, textWidth(tick.label, fontSize));
  }
  if (label.empty()) return;
  font.anchor = Font::Anchor::Middle;
  if (vertical) {
    // Reads bottom to top on either side; its baseline sits beyond the labels.
    const double x = edge + sign * (tickLength + 2 * gap + widest) + (sign > 0 ? fontSize : 0.0);
    font.rotation = -90.0;
    text(x, panel.top + panel.height / 2, label, font);
  } else {
    const double y = side == Side::Bottom ? edge + tickLength + 2 * gap + 2.1 * fontSize
                                          : edge - tickLength - 2 * gap - 1.1 * fontSize;
    text(panel.left + panel.width / 2, y, label, font);
  }
}

Eigen::Vector2d SvgCanvas::legend(double x, double y, const std::vector<LegendEntry>& entries,
                                  double fontSize) {
  const double row = 1.7 * fontSize, sample = 30.0, pad = 8.0;
  double widest = 0.0;
  for (const LegendEntry& e : entries)
    widest = std::max(widest, textWidth(e.label, fontSize));
  const double width = sample + widest + 3 * pad, height = row * entries.size() + pad;
  // A panel whose data coordinates are canvas pixels, y negated (data y is up).
  const Panel pixels{0, 0, double(width_), double(height_), 0, double(width_), -double(height_), 0};
  Style box;
  box.stroke = "#888888";
  box.fill = "white";
  box.opacity = 0.92;
  polygon(pixels, {{x, -y}, {x + width, -y}, {x + width, -y - height}, {x, -y - height}}, box);
  Font font;
  font.size = fontSize;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double middle = y + pad / 2 + row * (i + 0.5);
    const Eigen::Vector2d a(x + pad, -middle), b(x + pad + sample, -middle);
    // Round caps reach half the stroke beyond the ends: keep them in the sample.
    const Eigen::Vector2d inset(e.style.round ? e.style.width / 2 : 0.0, 0.0);
    if (e.line) line(pixels, a + inset, b - inset, e.style);
    if (e.marker) marker(pixels, (a + b) / 2, e.shape, 0.8 * fontSize, e.markerStyle);
    text(x + 2 * pad + sample, middle + 0.35 * fontSize, e.label, font);
  }
  return {width, height};
}

std::vector<SvgCanvas::Tick> SvgCanvas::ticks(double first, double last, double step,
                                              const char* format) {
  std::vector<Tick> out;
  for (int i = 0; first + i * step <= last + 1e-9 * std::abs(step); ++i) {
    const double v = first + i * step;
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, format, std::abs(v) < 1e-12 ? 0.0 : v);
    out.push_back({v, buffer});
  }
  return out;
}

double SvgCanvas::textWidth(const std::string& text, double fontSize) {
  // Glyphs, not bytes: UTF-8 continuation bytes (10xxxxxx) start no glyph.
  const auto glyphs = std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  });
  return 0.6 * fontSize * glyphs;
}

std::string SvgCanvas::svg() const {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
         "width=\"" +
         std::to_string(width_) + "\" height=\"" + std::to_string(height_) + "\" viewBox=\"0 0 " +
         std::to_string(width_) + " " + std::to_string(height_) +
         "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n" + body_ + "</svg>\n";
}

void SvgCanvas::save(const std::string& path) const {
  std::ofstream file(path, std::ios::binary);
  if (!file) throw Error("cannot open '" + path + "' for writing");
  file << svg();
  file.close();
  if (!file) throw Error("failed to write '" + path + "'");
}

}  // namespace cdf_mppi::bench
