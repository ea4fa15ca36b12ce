#pragma once
// SvgCanvas: the figures in docs/, drawn by the project's own programs.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cdf_mppi::bench {

/// A colour of 8 bits per channel.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  std::string hex() const;  ///< "#rrggbb"
};

/// Matplotlib's viridis at t in [0, 1] (clamped): perceptually uniform, so
/// equal steps of a value look like equal steps of colour, and readable in
/// grey and by colour-blind readers.
Rgb viridis(double t);

/// A writer of one self-contained SVG figure.
///
/// The canvas has a fixed size in pixels (y down); a Panel maps a box of data
/// coordinates (y up) onto a rectangle of it, and every drawing call but
/// text() takes data coordinates through a panel. Shapes are painted in call
/// order, later ones on top. A raster (a colour map) is embedded as a base64
/// PNG, so the file needs nothing beside it.
class SvgCanvas {
 public:
  /// How a shape is painted. Colours are SVG colours ("#rrggbb", "white");
  /// "none" paints nothing.
  struct Style {
    std::string stroke = "black";
    std::string fill = "none";
    double width = 1.0;    ///< stroke width (px)
    double opacity = 1.0;  ///< of the whole shape
    std::string dash;      ///< SVG dash array such as "6 3"; empty: solid
    bool round = false;    ///< round caps and joins: a capsule seen from the side
    /// When not empty, the line is first stroked 3 px wider in this colour,
    /// so that it stays visible over any background.
    std::string halo;
  };

  struct Font {
    enum class Anchor { Start, Middle, End };
    double size = 13.0;  ///< px
    std::string colour = "black";
    Anchor anchor = Anchor::Start;
    bool bold = false;
    double rotation = 0.0;  ///< degrees, clockwise, about the anchor point
  };

  /// A rectangle of the canvas showing the data box [xMin, xMax] x [yMin, yMax].
  struct Panel {
    double left = 0, top = 0, width = 100, height = 100;  ///< px
    double xMin = 0, xMax = 1, yMin = 0, yMax = 1;        ///< data

    Eigen::Vector2d toPixel(const Eigen::Vector2d& p) const;
    double pixelsPerUnitX() const { return width / (xMax - xMin); }
    double pixelsPerUnitY() const { return height / (yMax - yMin); }
  };

  struct Tick {
    double value = 0.0;  ///< data coordinate
    std::string label;
  };
  enum class Side { Left, Right, Bottom, Top };
  enum class Marker { Circle, Square, Diamond, Cross, Star };

  /// Pixels in rows, top row first.
  struct Raster {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;  ///< width * height
  };

  /// One row of a legend: a short line in `style` (when `line`) and/or a marker.
  struct LegendEntry {
    std::string label;
    Style style;
    bool line = true;
    bool marker = false;
    Marker shape = Marker::Circle;
    Style markerStyle;
  };

  SvgCanvas(int width, int height, const std::string& background = "white");

  int width() const { return width_; }
  int height() const { return height_; }
  /// Changes the size, for figures whose height is known once laid out.
  void setSize(int width, int height);

  void line(const Panel& panel, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
            const Style& style);
  void polyline(const Panel& panel, const std::vector<Eigen::Vector2d>& points, const Style& style);
  /// Many separate segments as one path (a contour traced cell by cell).
  void segments(const Panel& panel, const std::vector<std::array<Eigen::Vector2d, 2>>& segments,
                const Style& style);
  /// A closed polygon, filled with style.fill.
  void polygon(const Panel& panel, const std::vector<Eigen::Vector2d>& points, const Style& style);
  /// A circle of `radius` in data units (an ellipse where the panel's axes
  /// have different scales).
  void circle(const Panel& panel, const Eigen::Vector2d& centre, double radius, const Style& style);
  /// A marker of `size` px across, centred on a data point.
  void marker(const Panel& panel, const Eigen::Vector2d& at, Marker shape, double size,
              const Style& style);
  /// The raster stretched over the whole panel.
  void image(const Panel& panel, const Raster& raster);

  /// Text at a canvas point (px); its baseline passes through y.
  void text(double x, double y, const std::string& text, const Font& font);
  /// The panel's outline, in `style` or a thin black line.
  void frame(const Panel& panel, const Style& style);
  void frame(const Panel& panel);
  /// Tick marks and their labels along one side of the panel, and the axis
  /// label beyond them (rotated on the left and right sides).
  void axis(const Panel& panel, Side side, const std::vector<Tick>& ticks, const std::string& label,
            double fontSize = 12.0);
  /// A boxed legend whose top-left corner is at canvas point (x, y); returns
  /// the box's width and height (px) for placing what comes next.
  Eigen::Vector2d legend(double x, double y, const std::vector<LegendEntry>& entries,
                         double fontSize = 12.0);

  /// Ticks first, first + step, ... up to last, labelled with printf `format`.
  static std::vector<Tick> ticks(double first, double last, double step, const char* format = "%g");
  /// Rough width of `text` in px (DejaVu Sans averages 0.6 em a glyph), for layout.
  static double textWidth(const std::string& text, double fontSize);

  /// The finished document.
  std::string svg() const;
  /// Writes svg() to `path`; throws Error when the file cannot be written.
  void save(const std::string& path) const;

 private:
  void append(const std::string& element);

  int width_, height_;
  std::string body_;
};

}  // namespace cdf_mppi::bench
