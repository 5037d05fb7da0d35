fn main() {
    let p = std::env::args().nth(1).unwrap();
    let g = patina::file::load(std::path::Path::new(&p)).unwrap();
    let prog = patina::compile::compile(&g).unwrap();
    let m = patina::wgsl::generate(&prog, patina::wgsl::Root::Material, patina::wgsl::ParamSource::Buffer).unwrap();
    match m.validate() {
        Ok(_) => println!("ok {} bytes", m.source.len()),
        Err(d) => {
            for x in d {
                println!("{x}");
            }
        }
    }
    if std::env::args().nth(2).is_some() {
        println!("{}", m.source);
    }
}
