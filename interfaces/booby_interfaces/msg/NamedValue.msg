# One named number (a metric, a bound, a ratio).
string name
float64 value              # NaN: not defined
