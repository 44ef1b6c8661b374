use mediabench::replay::{declares_to_set, read_png16, replay};
use mediabench::sampling::{MethodConfig, Plan, ProfileId};
use mediabench::scene::catalogue;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (dir, profile) = if args.get(1).map(|s| s.as_str()) == Some("3.8") {
        ("tests/fixtures/oracle-3.8", ProfileId::Pov38)
    } else {
        ("tests/fixtures/oracle", ProfileId::Pov370)
    };
    let mut rdr = csv::Reader::from_path(format!("{dir}/index.csv")).unwrap();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let (file, scene, declares, ms) =
            (&rec[0], &rec[1], &rec[5], rec[6].parse::<u64>().unwrap());
        let sc = catalogue::get(scene).unwrap().unwrap();
        let mut cfg = MethodConfig::new(profile);
        cfg.pov_version = "3.7".parse().unwrap();
        for (k, v) in declares_to_set(declares).unwrap() {
            cfg.settings.set(&k, &v).unwrap();
        }
        let plan = Plan::new(&sc, &cfg).unwrap();
        let (w, h, codes) = read_png16(std::path::Path::new(&format!("{dir}/{file}"))).unwrap();
        let img = replay(&plan, w, h);
        let mine = img.codes();
        let mut exact = 0;
        let mut within1 = 0;
        let mut maxd = 0i32;
        let mut first_bad = None;
        for (i, (a, b)) in mine.iter().zip(&codes).enumerate() {
            let d = (0..3)
                .map(|c| (a[c] as i32 - b[c] as i32).abs())
                .max()
                .unwrap();
            if d == 0 {
                exact += 1
            }
            if d <= 1 {
                within1 += 1
            } else if first_bad.is_none() {
                first_bad = Some(i)
            }
            maxd = maxd.max(d);
        }
        println!(
            "{:40} px {:5} exact {:5} <=1 {:5} maxd {:6} ms {:6}/{:6} {} first_bad {:?}",
            file,
            w * h,
            exact,
            within1,
            maxd,
            img.media_samples,
            ms,
            if img.media_samples == ms {
                "OK"
            } else {
                "DIFF"
            },
            first_bad
        );
    }
}
