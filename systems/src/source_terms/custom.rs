//! Source terms of a program's own, which a scene names: `Custom(name: "vegetation",
//! params: (...))`. The program registers a builder under the name; the run hands it
//! the scene's parameters and the set its systems go in, the term's place in the
//! scene's order of source terms.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use serde::de::DeserializeOwned;
use swesph_engine::scene::{Scene, SourceTerm};
use swesph_engine::schedule::Plugin;

use super::{SceneSourceTerm, kinds};

/// Where a scene names a term no program registered: the example that shows how.
pub const CUSTOM_TERM_EXAMPLE: &str = "examples/vegetation.rs";

/// A registered term's builder: its parameters as the scene writes them, and its set.
type Build = dyn Fn(&ron::Value, SceneSourceTerm) -> Result<Arc<dyn Plugin>, String> + Send + Sync;

/// A program's own source terms, by the name a scene's `Custom` entry gives them.
#[derive(Clone, Default)]
pub struct CustomTerms(BTreeMap<String, Arc<Build>>);

impl CustomTerms {
    /// Registers `build` under `name`: a scene's `Custom(name: ..., params: P)` becomes
    /// the plugin `build(params, set)` returns, or its error (`field: what`, a parameter
    /// out of range). The plugin puts its systems in `set` (inside
    /// `ForceStage::SourceTerms`), so that they run in the scene's order of source
    /// terms, and adds only to the accelerations there.
    pub fn register<P, T>(
        &mut self,
        name: &str,
        build: impl Fn(P, SceneSourceTerm) -> Result<T, String> + Send + Sync + 'static,
    ) -> &mut Self
    where
        P: DeserializeOwned,
        T: Plugin + 'static,
    {
        let build = move |params: &ron::Value, set| {
            let params = params.clone().into_rust::<P>().map_err(|e| e.to_string())?;
            Ok(Arc::new(build(params, set)?) as Arc<dyn Plugin>)
        };
        self.0.insert(name.to_string(), Arc::new(build));
        self
    }

    /// The names registered.
    pub fn names(&self) -> Vec<&str> {
        self.0.keys().map(String::as_str).collect()
    }

    /// Whether the scene read from `file` can run with these terms: `file: field: what`
    /// where [`Self::plugins_for`] fails.
    pub fn check(&self, scene: &Scene, file: &Path) -> Result<(), String> {
        match self.plugins_for(scene) {
            Ok(_) => Ok(()),
            Err(e) => Err(format!("{}: {e}", file.display())),
        }
    }

    /// The plugins of the scene's custom terms, in its order; an error, `field: what`,
    /// where the scene names a term not registered or gives parameters it cannot read.
    pub fn plugins_for(&self, scene: &Scene) -> Result<Vec<Arc<dyn Plugin>>, String> {
        let sets = kinds(&scene.source_terms);
        let mut plugins = Vec::new();
        for (i, term) in scene.source_terms.iter().enumerate() {
            let SourceTerm::Custom { name, params } = term else {
                continue;
            };
            let field = format!("source_terms[{i}]");
            let Some(build) = self.0.get(name) else {
                let has = match self.names() {
                    names if names.is_empty() => "none".to_string(),
                    names => names.join(", "),
                };
                return Err(format!(
                    "{field}: \"{name}\" is no built-in source term, and this program registers none of that name (its own: {has}); a program of your own registers it with CustomTerms::register, as {CUSTOM_TERM_EXAMPLE} does"
                ));
            };
            let set = SceneSourceTerm(sets.iter().position(|k| k.name() == name).expect("a kind"));
            plugins.push(build(params, set).map_err(|e| format!("{field}.params: {e}"))?);
        }
        Ok(plugins)
    }
}
