fn main() {
    let g = patina::file::load(std::path::Path::new("graphs/wood.ron")).unwrap();
    let prog = patina::compile::compile(&g).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..20 {
        let m = patina::wgsl::generate(&prog, patina::wgsl::Root::Material, patina::wgsl::ParamSource::Buffer).unwrap();
        m.validate().unwrap();
    }
    println!("{:?} per module", t.elapsed() / 20);
}
