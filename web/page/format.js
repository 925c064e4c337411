// The dashboard's number formatting, one file for the page (a classic script: it defines
// window.wingmanFormat) and for Node (require(): the unit test tests/web/format_test.js).
"use strict";
(function (root) {
  /// `v` with `digits` significant digits (default 4) and no trailing zeros after the decimal
  /// point: 310 -> "310", 0.5 -> "0.5", 3.14159 -> "3.142", -2.5e-4 -> "-2.5e-4", 1e21 -> "1e21".
  /// Magnitudes under 1e-3 or from 1e5 on are written as mantissa e exponent. null or undefined:
  /// "-"; NaN, Infinity and -Infinity are written as such (a diverged value stays visible).
  function fmt(v, digits = 4) {
    if (v === undefined || v === null) return "-";
    if (Number.isNaN(v)) return "NaN";
    if (v === Infinity) return "Infinity";
    if (v === -Infinity) return "-Infinity";
    if (v === 0) return "0";  // and -0
    const a = Math.abs(v);
    const trim = (s) => (s.includes(".") ? s.replace(/0+$/, "").replace(/\.$/, "") : s);
    if (a < 1e-3 || a >= 1e5) {
      const [mantissa, exponent] = v.toExponential(digits - 1).split("e");
      return trim(mantissa) + "e" + exponent.replace(/^\+/, "");
    }
    // toFixed, not toPrecision: toPrecision writes 12345 as "1.235e+4".
    const decimals = Math.max(0, digits - 1 - Math.floor(Math.log10(a)));
    return trim(v.toFixed(decimals));
  }

  const api = { fmt };
  if (typeof module === "object" && module.exports) module.exports = api;
  else root.wingmanFormat = api;
})(this);
