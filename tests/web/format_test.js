// Unit test of the dashboard's number formatter (web/page/format.js, the file the page loads).
// Usage: node format_test.js PATH/TO/format.js. Exit 0 when every case holds, 1 otherwise
// (each failing case on stderr).
"use strict";
const { fmt } = require(require("path").resolve(process.argv[2]));

const cases = [
  // integers keep their zeros
  [[310], "310"], [[1000], "1000"], [[10], "10"], [[100, 3], "100"], [[12345], "12345"],
  [[99999], "99999"], [[0], "0"], [[-0], "0"], [[7], "7"],
  // decimals lose trailing zeros only
  [[0.5], "0.5"], [[2.5], "2.5"], [[1.1], "1.1"], [[3.14159], "3.142"], [[0.0012346], "0.001235"],
  [[310.04, 3], "310"], [[1.2, 3], "1.2"], [[0.02], "0.02"], [[9.99996], "10"],
  // negative numbers
  [[-310], "-310"], [[-0.5], "-0.5"], [[-3.14159], "-3.142"], [[-2.5e-4], "-2.5e-4"],
  // exponents
  [[1e-7], "1e-7"], [[1.5e-7], "1.5e-7"], [[1e21], "1e21"], [[-1e21], "-1e21"], [[1e5], "1e5"],
  [[123456], "1.235e5"], [[0.000999], "9.99e-4"], [[1.23456e-7, 3], "1.23e-7"],
  // not numbers
  [[NaN], "NaN"], [[Infinity], "Infinity"], [[-Infinity], "-Infinity"], [[undefined], "-"],
  [[null], "-"],
];
let failed = 0;
for (const [args, want] of cases) {
  const got = fmt(...args);
  if (got !== want) {
    failed += 1;
    console.error(`fmt(${args.map(String).join(", ")}) = ${JSON.stringify(got)}, expected ${JSON.stringify(want)}`);
  }
}
console.log(`${cases.length - failed} of ${cases.length} cases hold`);
process.exit(failed ? 1 : 0);
