let e0 = $p.edge0;
let e1 = $p.edge1;
if (e1 == e0) {
    return $out(select(1.0, 0.0, in_value < e0));
}
return $out(patina_smooth(0u, patina_clamp01((in_value - e0) / (e1 - e0))));
