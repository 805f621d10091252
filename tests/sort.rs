//! The GPU radix sort against `sort_by_key` (stable).

mod common;

use common::{Rng, gpu, serial};
use onde_sph::read_buffer;
use onde_sph::sort::RadixSort;
use wgpu::util::DeviceExt;

fn gpu_sort(keys: &[u32], bits: u32) -> (Vec<u32>, Vec<u32>) {
    let mut sorter = RadixSort::new(&gpu().device, keys.len() as u32);
    sort_with(&mut sorter, keys, bits)
}

/// Sorts `keys` with an existing sorter (of at least their length).
/// One sort at a time: on OpenGL a submission holds the adapter's context
/// while it runs, and a 1 M-key sort held it past the 6 s another test
/// thread may wait for it (CI, 2026-12-16: "Could not lock adapter context").
fn sort_with(sorter: &mut RadixSort, keys: &[u32], bits: u32) -> (Vec<u32>, Vec<u32>) {
    sort_prefix(sorter, keys, bits, None)
}

/// Sorts `keys`, or, given `len`, only their first `len`: the length the
/// sort reads from its `dims` buffer is overwritten after `prepare`, as a
/// GPU pass does for a fluid that flows (`dfsph::sort_args`).
fn sort_prefix(
    sorter: &mut RadixSort,
    keys: &[u32],
    bits: u32,
    len: Option<u32>,
) -> (Vec<u32>, Vec<u32>) {
    let _serial = serial();
    let g = gpu();
    let n = keys.len() as u32;
    let vals: Vec<u32> = (0..n).collect();
    let usage =
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
    // at least one element: zero-sized bindings are not allowed
    let pad = |v: &[u32]| if v.is_empty() { vec![0u32] } else { v.to_vec() };
    let kb = g
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("test keys"),
            contents: bytemuck::cast_slice(&pad(keys)),
            usage,
        });
    let vb = g
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("test vals"),
            contents: bytemuck::cast_slice(&pad(&vals)),
            usage,
        });
    sorter.prepare(&g.queue, n, bits);
    if let Some(len) = len {
        let words = onde_sph::sort::dims_words(len);
        g.queue
            .write_buffer(sorter.dims(), 0, bytemuck::cast_slice(&words));
    }
    let binding = sorter.bind(&g.device, &kb, &vb);
    let mut enc = g.device.create_command_encoder(&Default::default());
    sorter.encode(&mut enc, &binding, None);
    g.queue.submit([enc.finish()]);
    let mut k: Vec<u32> = read_buffer(&g.device, &g.queue, &kb).unwrap();
    let mut v: Vec<u32> = read_buffer(&g.device, &g.queue, &vb).unwrap();
    k.truncate(keys.len());
    v.truncate(keys.len());
    (k, v)
}

fn reference(keys: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let mut pairs: Vec<(u32, u32)> = keys.iter().copied().zip(0..).collect();
    pairs.sort_by_key(|p| p.0);
    pairs.into_iter().unzip()
}

fn check(n: usize, bits: u32, distinct: u32, seed: u64) {
    let mut rng = Rng(seed);
    let mask = if bits == 32 {
        u32::MAX
    } else {
        (1 << bits) - 1
    };
    let keys: Vec<u32> = (0..n)
        .map(|_| (rng.next_u32() % distinct.max(1)).wrapping_mul(2654435761) & mask)
        .collect();
    let (k, v) = gpu_sort(&keys, bits);
    let (rk, rv) = reference(&keys);
    assert_eq!(k, rk, "keys differ for n = {n}, bits = {bits}");
    assert_eq!(
        v, rv,
        "values (stability) differ for n = {n}, bits = {bits}"
    );
}

const SIZES: [usize; 8] = [0, 1, 255, 256, 257, 4097, 100_003, 1_048_576];

#[test]
fn random_full_width_keys() {
    for (i, n) in SIZES.into_iter().enumerate() {
        check(n, 32, u32::MAX, 1 + i as u64);
    }
}

#[test]
fn heavily_duplicated_keys() {
    for (i, n) in SIZES.into_iter().enumerate() {
        check(n, 32, 7, 100 + i as u64);
    }
}

#[test]
fn only_the_bits_in_use() {
    // 13 bits take four 4-bit passes (even: the pairs end where they
    // began); 4 and 12 bits take one and three (odd: they end in the
    // scratch buffers and are copied back)
    for (i, n) in [1000usize, 65_537].into_iter().enumerate() {
        check(n, 13, 1 << 13, 200 + i as u64);
        check(n, 4, 16, 300 + i as u64);
        check(n, 12, 1 << 12, 350 + i as u64);
    }
}

#[test]
fn all_keys_equal_keeps_order() {
    let keys = vec![42u32; 5000];
    let (k, v) = gpu_sort(&keys, 8);
    assert!(k.iter().all(|&x| x == 42));
    assert_eq!(v, (0..5000).collect::<Vec<u32>>());
}

#[test]
fn already_sorted_and_reversed() {
    let up: Vec<u32> = (0..70_000).collect();
    let down: Vec<u32> = (0..70_000).rev().collect();
    for keys in [up, down] {
        let (k, v) = gpu_sort(&keys, 17);
        let (rk, rv) = reference(&keys);
        assert_eq!((k, v), (rk, rv));
    }
}

/// The edges of a 1 024-pair tile, with 24-bit keys (six passes).
#[test]
fn tile_edges_with_24_bit_keys() {
    for (i, n) in [1023usize, 1024, 1025].into_iter().enumerate() {
        check(n, 24, 1 << 24, 400 + i as u64);
    }
}

/// More than 4 096 tiles: the scan's tile counts span several of its
/// rounds (three passes, odd).
#[test]
fn more_than_4096_tiles() {
    check(4096 * 1024 + 3, 12, 1 << 12, 500);
}

/// A sorter made for many pairs, then prepared for fewer: the second sort
/// reads and writes only its own pairs.
#[test]
fn a_sorter_reused_with_a_smaller_n() {
    let mut sorter = RadixSort::new(&gpu().device, 100_000);
    let mut rng = Rng(600);
    for n in [100_000usize, 3_000, 1_025] {
        let keys: Vec<u32> = (0..n).map(|_| rng.next_u32() & 0xffff).collect();
        let (k, v) = sort_with(&mut sorter, &keys, 16);
        assert_eq!((k, v), reference(&keys), "n = {n} after a larger sort");
    }
}

/// A length set on the GPU after `prepare` sorts that prefix only, through
/// the tiles' edges, with even and odd pass counts (13 and 12 bits).
#[test]
fn a_length_set_on_the_gpu_sorts_that_prefix() {
    let mut rng = Rng(600);
    let keys: Vec<u32> = (0..9000).map(|_| rng.next_u32() & 0x1fff).collect();
    let mut sorter = RadixSort::new(&gpu().device, keys.len() as u32);
    for (len, bits) in [
        (0u32, 13),
        (1, 12),
        (1023, 13),
        (1025, 12),
        (7000, 13),
        (9000, 12),
    ] {
        let keys: Vec<u32> = keys.iter().map(|k| k & ((1 << bits) - 1)).collect();
        let (k, v) = sort_prefix(&mut sorter, &keys, bits, Some(len));
        let (rk, rv) = reference(&keys[..len as usize]);
        let len = len as usize;
        assert_eq!(
            (&k[..len], &v[..len]),
            (&rk[..], &rv[..]),
            "length {len}, {bits} bits"
        );
    }
}
