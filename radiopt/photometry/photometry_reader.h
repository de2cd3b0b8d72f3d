// Readers of the two photometric file formats luminaire makers publish
// (photometry/, base/ only): IES LM-63 (.ies; the 1986, 1991, 1995, 2002 and
// 2019 editions) and EULUMDAT (.ldt). Each gives a PhotometricTable: I(C, γ)
// in cd, its integrated flux, the declared lamp flux and the input power.
//
// IES LM-63 (ANSI/IES LM-63-2002, LM-63-19):
//   * Line 1 names the edition ("IESNA:LM-63-2002", "IES:LM-63-2019",
//     "IESNA91"; none = 1986). Keyword lines "[KEY]text" follow; "[MORE]"
//     continues the previous keyword. Text may be Latin-1 (converted to UTF-8).
//   * "TILT=NONE", "TILT=INCLUDE" (tilt data follows in the file) or
//     "TILT=<file>" (tilt data in a file beside the .ies; read through the
//     options' callback, else a clear error). The factors are kept in
//     PhotometricTable::tilt; scene/ applies them at a light's aim.
//   * Then, free-format numbers separated by blanks, commas or line ends:
//     lamps, lumens per lamp (-1 = absolute photometry), candela multiplier,
//     vertical and horizontal angle counts, photometric type (only 1 = type C
//     is supported; 2 = B and 3 = A are named in the error), units (1 feet,
//     2 metres), width, length, height; ballast factor, ballast-lamp factor
//     (1991/1995; "future use" or file generation type since 2002), input
//     watts; vertical angles; horizontal angles; candela values, one
//     horizontal angle after another.
//   * Candela = value × multiplier × ballast factor (× ballast-lamp factor in
//     the editions that define it). Horizontal angles 0 / 0–90 / 0–180 /
//     90–270 / 0–360 give the symmetry; steps need not be equal.
//   * Lamp flux = lamps × lumens per lamp (0 with -1).
//
// EULUMDAT (Stockmar 1990, as DIALux and Relux write it): one field per line,
// CR LF or LF; decimal commas accepted. Lines 1–26 header (Isym on line 3:
// 0 none, 1 axial, 2 about C0–C180, 3 about C90–C270, 4 quadrants; Mc, Dc,
// Ng, Dg; luminous area on lines 16–17 in mm; DFF, LOR (%), intensity
// conversion factor, tilt, number of lamp sets n), n lamp sets of six lines
// (lamp count, type, total lamp flux lm, colour temperature, CRI, watts), 10
// direct ratios, Mc C angles, Ng γ angles, then the stored planes' values in
// cd per 1000 lm of lamp flux (Isym 0: all Mc; 1: one; 2: C0–C180; 3:
// C90–C270; 4: C0–C90). Candela = value × lamp flux of the chosen set / 1000
// × conversion factor; the integrated flux should be lamp flux × LOR / 100;
// power = the set's watts. A negative lamp count (absolute photometry in DIALux) is read
// as its absolute value.
//
// Errors: every problem is an InvalidArgument line "<file>: line N: what"
// (NotFound for a missing file or tilt file; Unimplemented for type A/B).
//
//   StatusOr<PhotometricTable> t = ReadPhotometryFile("lights/RAB_7.ies");
//   if (!t.ok()) { std::cerr << t.status() << "\n"; return 1; }
//
// Thread safety: the functions are reentrant.
#ifndef RADIOPT_PHOTOMETRY_PHOTOMETRY_READER_H_
#define RADIOPT_PHOTOMETRY_PHOTOMETRY_READER_H_

#include <functional>
#include <string>

#include "radiopt/base/status.h"
#include "radiopt/photometry/photometric_table.h"

namespace radiopt {

struct PhotometryReadOptions {
  // Reads the file an IES "TILT=<name>" line names (`name` as written) and
  // returns its text; null = tilt files are an error. ReadPhotometryFile sets
  // one that reads `name` from the .ies file's folder.
  std::function<StatusOr<std::string>(const std::string& name)> read_tilt_file;
  // EULUMDAT: which lamp set (0-based) the intensities are scaled to and the
  // power is taken from (must be < the file's number of sets).
  int eulumdat_lamp_set = 0;
};

// Parses IES LM-63 text; `source` names the file in messages.
StatusOr<PhotometricTable> ParseIes(const std::string& text, const std::string& source,
                                    const PhotometryReadOptions& options = {});
// Parses EULUMDAT text; `source` names the file in messages.
StatusOr<PhotometricTable> ParseEulumdat(const std::string& text, const std::string& source,
                                         const PhotometryReadOptions& options = {});

// Reads `path` by its extension (.ies or .ldt, any case); NotFound if it
// cannot be read, InvalidArgument for another extension. Tilt files are read
// from the folder of `path` only; options.read_tilt_file, if set, is used
// instead.
StatusOr<PhotometricTable> ReadPhotometryFile(const std::string& path,
                                              PhotometryReadOptions options = {});

}  // namespace radiopt

#endif  // RADIOPT_PHOTOMETRY_PHOTOMETRY_READER_H_
