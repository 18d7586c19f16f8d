<?xml version="1.0" ?>
<System openmmVersion="7.7" type="System" version="1">
	<PeriodicBoxVectors>
		<A x="2" y="0" z="0"/>
		<B x="0" y="2" z="0"/>
		<C x="0" y="0" z="2"/>
	</PeriodicBoxVectors>
	<Particles>
		<Particle mass="2"/>
		<Particle mass="2"/>
		<Particle mass="2"/>
	</Particles>
	<Constraints/>
	<Forces>
		<Force cutoff="1" forceGroup="0" includeSelfDensity="1" method="0" name="CustomDensityForce" type="CustomDensityForce" version="1">
			<EmbeddingFunctions>
				<Setting expression="m*(rho-0.8)^2/rho" type="-1"/>
			</EmbeddingFunctions>
			<DensityFunctions>
				<Setting expression="lucy2d(r,1.5)" typeI="-1" typeJ="-1"/>
			</DensityFunctions>
			<PairFunctions/>
			<GlobalParameters/>
			<EnergyParameterDerivatives/>
			<Functions/>
			<Particles>
				<Particle m="2" type="0"/>
				<Particle m="2" type="0"/>
				<Particle m="2" type="0"/>
			</Particles>
		</Force>
	</Forces>
</System>
