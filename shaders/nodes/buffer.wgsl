// Every buffer node: its outputs are its image (computed on the CPU), sampled at p.xy.
return $buffer;
