let a = $p.from_min;
let span = $p.from_max - a;
var t = select((in_value - a) / span, 0.0, span == 0.0);
if ($p.clamp) {
    t = patina_clamp01(t);
}
return $out(patina_lerp($p.to_min, $p.to_max, t));
