use super::*;

fn s(name: &str) -> Expr {
    Expr::sym(Symbol::new(name, SymKind::Free))
}

#[test]
fn hash_consing_shares_structure() {
    let (x, y) = (s("x"), s("y"));
    let a = (x + y).sin() * x;
    let b = x * (y + x).sin();
    assert_eq!(a, b);
    assert_eq!(a.index(), b.index());
}

#[test]
fn like_terms_and_powers_collect() {
    let (x, y) = (s("x"), s("y"));
    assert_eq!(x + x, 2 * x);
    assert_eq!(x * x * x, x.powi(3));
    assert_eq!(x * y - y * x, Expr::zero());
    assert_eq!(x.powi(2) / x, x);
    assert_eq!((2 * x) * (3 * y) / 6, x * y);
    assert_eq!(x - x + 1, Expr::one());
    assert_eq!(x * Expr::zero(), Expr::zero());
    assert_eq!((x * y).powi(2), x.powi(2) * y.powi(2));
}

#[test]
fn exact_rationals() {
    let x = s("x");
    let tenth = Expr::rational(1, 10);
    let e = tenth * x + Expr::rational(2, 10) * x;
    assert_eq!(e, Expr::rational(3, 10) * x);
    assert_eq!(e.to_string(), "3*x/10");
    assert_eq!(Expr::int(4).sqrt(), Expr::int(2));
    assert_eq!(Expr::rational(9, 4).pow(Expr::rational(-1, 2)), Expr::rational(2, 3));
}

#[test]
fn trig_signs_and_pythagoras() {
    let (x, y) = (s("x"), s("y"));
    assert_eq!((-x).sin(), -x.sin());
    assert_eq!((-x).cos(), x.cos());
    assert_eq!(x.sin().powi(2) + x.cos().powi(2), Expr::one());
    let e = 3 * y * x.sin().powi(2) + 3 * y * x.cos().powi(2) + y;
    assert_eq!(e, 4 * y);
    assert_eq!(Expr::zero().cos(), Expr::one());
}

#[test]
fn display_is_readable() {
    let (x, y) = (s("x"), s("y"));
    assert_eq!((x - 2 * y).to_string(), "x - 2*y");
    assert_eq!((x / y).to_string(), "x/y");
    assert_eq!((x + y).sqrt().to_string(), "sqrt(x + y)");
    assert_eq!(((x + y) * x.cos()).to_string(), "cos(x)*(x + y)");
}

#[test]
fn order_is_independent_of_creation_order() {
    let keys = |names: [&str; 3]| {
        let es: Vec<Expr> = names.iter().map(|n| s(n).sin()).collect();
        let mut ks: Vec<_> = es.iter().map(|e| (e.to_string(), e.sort_key())).collect();
        ks.sort_by_key(|k| k.1);
        ks.into_iter().map(|k| k.0).collect::<Vec<_>>()
    };
    assert_eq!(keys(["c1", "a1", "b1"]), keys(["b1", "c1", "a1"]));
}

#[test]
fn a_scoped_arena_is_freed_and_the_outer_one_restored() {
    let (x, y) = (s("x"), s("y"));
    let outer = (x + y).sin();
    let next = s("probe_before").index();
    let (first, text) = scoped(|| {
        // A fresh arena: its first node is numbered 0.
        let z = s("z");
        let e = (0..1000).fold(z, |acc, k| (acc * k + z).cos());
        (z.index(), e.to_string().len())
    });
    assert_eq!(first, 0, "a fresh arena numbers from zero");
    assert!(text > 1000);
    // Nothing the scope built is left: the next node takes the next index.
    assert_eq!(s("probe_after").index(), next + 1);
    assert_eq!(outer.to_string(), "sin(x + y)");
    let unwound = std::panic::catch_unwind(|| scoped(|| panic!("inside")));
    assert!(unwound.is_err());
    assert_eq!(outer, (y + x).sin(), "restored after a panic too");
}

#[test]
fn shared_terms_have_unique_names_that_do_not_depend_on_the_order() {
    // 6000 terms used twice each: five hex digits are bound to collide
    // for some (about 17 pairs are expected), which take `_2`.
    let x = s("x");
    let terms: Vec<Expr> = (0..6000).map(|k| (x + Expr::int(k + 2)) * x).collect();
    let roots: Vec<Expr> = terms.iter().flat_map(|&t| [t.sin(), t.cos()]).collect();
    let listing = shared_listing(&roots, &[], &[]);
    assert_eq!(listing.terms.len(), terms.len());
    let names: std::collections::HashSet<&str> = listing.terms.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names.len(), terms.len(), "every name is unique");
    assert!(
        listing.terms.iter().any(|(n, _)| n.ends_with("_2")),
        "colliding digits take suffixes"
    );
    assert!(
        listing
            .terms
            .iter()
            .all(|(n, _)| n.starts_with('$') && n[1..6].chars().all(|c| c.is_ascii_hexdigit()))
    );
    // The same terms asked for in the opposite order have the same names,
    // listed in the same order.
    let reversed: Vec<Expr> = roots.iter().rev().copied().collect();
    assert_eq!(shared_listing(&reversed, &[], &[]).terms, listing.terms);
}
