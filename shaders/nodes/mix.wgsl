let a = $to_out.a;
let b = $to_out.b;
return $out(a + in_t * (b - a));
