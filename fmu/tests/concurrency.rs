//! 8 FMU instances stepping at once on 4 threads, with FMU states taken, serialized,
//! deserialized and set between the steps (and one rewind per instance): every output and
//! every serialized state equals the serial run's, bit for bit. The instances move between the
//! threads (a shared queue hands out 100-step chunks), as a master with a thread pool does.

use biped_fmu::variables::by_name;
use biped_fmu_host::{fmi2_functions, Fmi2Functions, Fmu2, OK};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

/// The FMU under test: this crate's exported FMI 2.0 functions, linked in.
const BIPED: Fmi2Functions = fmi2_functions!(biped_fmu::fmi2::ffi, biped_fmu::guid);

const INSTANCES: usize = 8;
const THREADS: usize = 4;
const CHUNKS: u32 = 20;
const CHUNK: u32 = 100;
const H: f64 = 1e-3;
const OUTPUTS: [&str; 7] = ["q1", "q2", "q1d", "q2d", "hip_x", "energy", "omega_dv"];

fn vr(name: &str) -> u32 {
    by_name(name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

/// One instance and everything it produced.
struct Job {
    fmu: Fmu2,
    index: usize,
    chunk: u32,
    /// Bits of the outputs after every step, then the serialized states, in order.
    record: Vec<u64>,
    states: Vec<Vec<u8>>,
    /// The state at the start of chunk 5, replayed in chunk 10.
    saved: Option<Vec<u8>>,
}

impl Job {
    fn new(index: usize) -> Self {
        let mut fmu = Fmu2::new(BIPED, &format!("concurrent{index}"));
        // Different walkers: PD gains, a learning agent, a step-down input.
        assert_eq!(fmu.enter_init(), OK);
        let kp = 3.0 + 0.05 * index as f64;
        assert_eq!(fmu.set_real(&[vr("kp")], &[kp]), OK);
        if index % 3 == 2 {
            assert_eq!(fmu.set_integer(&[vr("controller_mode")], &[2]), OK);
        }
        assert_eq!(fmu.exit_init(), OK);
        Self { fmu, index, chunk: 0, record: Vec::new(), states: Vec::new(), saved: None }
    }

    fn steps(&mut self, n: u32) {
        let vrs: Vec<u32> = OUTPUTS.iter().map(|n| vr(n)).collect();
        for _ in 0..n {
            assert_eq!(self.fmu.step(H), OK, "instance {}", self.index);
            for &r in &vrs {
                let (s, x) = self.fmu.get_real(r);
                assert_eq!(s, OK);
                self.record.push(x.to_bits());
            }
        }
    }

    /// The next chunk: states around the steps, a step-down input, one rewind. True when done.
    fn run_chunk(&mut self) -> bool {
        let k = self.chunk;
        // Take a state, serialize it, deserialize it into a second one and set that: the walk
        // must go on as if nothing happened.
        let bytes = self.fmu.state_bytes().expect("state");
        let (s, mut st) = self.fmu.deserialize(&bytes);
        assert_eq!(s, OK);
        assert_eq!(self.fmu.set_state(st), OK);
        assert_eq!(self.fmu.free_state(&mut st), OK);
        if k == 5 {
            self.saved = Some(bytes.clone());
        }
        self.states.push(bytes);
        if k == 3 && self.index % 2 == 1 {
            assert_eq!(self.fmu.set_real(&[vr("step_down_height")], &[0.01 + 0.002 * self.index as f64]), OK);
        }
        self.steps(CHUNK);
        if k == 10 {
            // Rewind to chunk 5 and walk it again: the replay is recorded too.
            let saved = self.saved.take().expect("state of chunk 5");
            let (s, mut st) = self.fmu.deserialize(&saved);
            assert_eq!(s, OK);
            assert_eq!(self.fmu.set_state(st), OK);
            assert_eq!(self.fmu.free_state(&mut st), OK);
            self.steps(CHUNK);
        }
        self.chunk += 1;
        self.chunk == CHUNKS
    }
}

/// Per instance: the bits of its outputs after every step, and its serialized states.
type Results = Vec<(Vec<u64>, Vec<Vec<u8>>)>;

fn serial() -> Results {
    (0..INSTANCES)
        .map(|i| {
            let mut j = Job::new(i);
            while !j.run_chunk() {}
            (j.record, j.states)
        })
        .collect()
}

fn concurrent() -> (Results, usize) {
    let jobs: Arc<Vec<Mutex<Job>>> = Arc::new((0..INSTANCES).map(|i| Mutex::new(Job::new(i))).collect());
    let queue = Arc::new(Mutex::new((0..INSTANCES).collect::<VecDeque<usize>>()));
    let moves = Arc::new(Mutex::new(vec![Vec::new(); INSTANCES]));
    let threads: Vec<_> = (0..THREADS)
        .map(|t| {
            let (jobs, queue, moves) = (jobs.clone(), queue.clone(), moves.clone());
            std::thread::spawn(move || loop {
                let Some(i) = queue.lock().unwrap().pop_front() else {
                    if jobs.iter().all(|j| j.lock().unwrap().chunk == CHUNKS) {
                        return;
                    }
                    std::thread::yield_now();
                    continue;
                };
                // Only one thread holds an instance at a time (its index is queued once).
                let done = jobs[i].lock().unwrap().run_chunk();
                moves.lock().unwrap()[i].push(t);
                if !done {
                    queue.lock().unwrap().push_back(i);
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("a worker thread panicked");
    }
    let moves = moves.lock().unwrap();
    let migrated = moves.iter().filter(|m| m.windows(2).any(|w| w[0] != w[1])).count();
    let jobs = Arc::try_unwrap(jobs).ok().expect("threads joined");
    let results = jobs
        .into_iter()
        .map(|j| {
            let j = j.into_inner().unwrap();
            (j.record, j.states)
        })
        .collect();
    (results, migrated)
}

#[test]
fn eight_instances_on_four_threads_equal_the_serial_run_bit_for_bit() {
    let want = serial();
    let (got, migrated) = concurrent();
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g.0.len(), w.0.len(), "instance {i}: number of outputs");
        if let Some(k) = g.0.iter().zip(&w.0).position(|(a, b)| a != b) {
            panic!("instance {i}: output {} of step {} differs", OUTPUTS[k % OUTPUTS.len()], k / OUTPUTS.len());
        }
        assert_eq!(g.1, w.1, "instance {i}: serialized states");
    }
    // The instances really differ, and the replayed chunk equals the first pass.
    assert_ne!(want[0].0, want[1].0);
    let per_chunk = (CHUNK as usize) * OUTPUTS.len();
    for (i, (record, _)) in want.iter().enumerate() {
        let first = &record[5 * per_chunk..6 * per_chunk];
        let replay = &record[11 * per_chunk..12 * per_chunk];
        assert_eq!(first, replay, "instance {i}: the rewind replays chunk 5");
    }
    println!(
        "{INSTANCES} instances, {THREADS} threads, {} steps and {} FMU states each: identical bits; {migrated} instances moved between threads",
        CHUNKS * CHUNK + CHUNK,
        CHUNKS
    );
}
