fn main() { println!("onde"); }
